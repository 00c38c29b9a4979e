"""Constructed states for the parity tests: batched MJX states (BATCH envs) edited in place, and the plain
MuJoCo geometry used to build them (the per-gender model each twin was made from)."""

from __future__ import annotations

import math

import jax.numpy as jnp
import mujoco
import numpy as np

from mjx_assist.parity.sync import Twins, load_into_twin, unbatch

GRAVITY = 9.81
_twins: dict[str, Twins] = {}


def twins_for(robot: str) -> Twins:
    if robot not in _twins:
        _twins[robot] = Twins(robot)
    return _twins[robot]


def start(c, seed):
    """A reset batch with no tremor (the twin implements the re-anchored law of spec 1.1 only)."""
    s = c.start(seed=seed)
    return s.replace(info={**s.info, "impairment": jnp.zeros_like(s.info["impairment"])})


def with_data(state, **fields):
    return state.replace(data=state.data.replace(**{k: jnp.asarray(v, state.data.qpos.dtype) for k, v in fields.items()}))


def rot_angle(r_a: np.ndarray, r_b: np.ndarray) -> float:
    """Angle of the rotation between two frames; atan2 stays accurate near zero, where acos of the trace
    turns float32 rounding (1e-7) into 1e-3 rad."""
    r = np.asarray(r_a, float).T @ np.asarray(r_b, float).reshape(3, 3)
    sin = np.linalg.norm([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1]]) / 2
    return math.atan2(sin, (np.trace(r) - 1) / 2)


def mujoco_view(twin, u):
    """Plain MuJoCo data of one unbatched MJX state, on the twin's (gender's) model with its base pose."""
    m = twin.m
    base = m.body("robot_base").id
    m.body_pos[base], m.body_quat[base] = u.info["base_pos"], u.info["base_quat"]
    d = mujoco.MjData(m)
    d.qpos[:], d.qvel[:] = u.data.qpos, u.data.qvel
    mujoco.mj_kinematics(m, d)
    mujoco.mj_comPos(m, d)
    return m, d


def random_configs(c, state, rng):
    """Uniform arm and head angles within the limits (unlimited rolls within one turn), base moved and turned."""
    env = c.env
    n = state.data.qpos.shape[0]
    lo, hi = np.maximum(np.asarray(env.r_lo), -math.pi), np.minimum(np.asarray(env.r_hi), math.pi)
    h_lo, h_hi = np.asarray(state.info["human_lo"]), np.asarray(state.info["human_hi"])
    qpos = np.array(state.data.qpos)
    qpos[:, env.r_qadr] = rng.uniform(lo, hi, (n, 7))
    qpos[:, env.h_qadr] = rng.uniform(h_lo, h_hi)
    base_pos = np.asarray(state.info["base_pos"]) + rng.uniform(-0.1, 0.1, (n, 3))
    yaw = rng.uniform(-math.pi, math.pi, n)
    base_quat = np.stack([np.cos(yaw / 2), 0 * yaw, 0 * yaw, np.sin(yaw / 2)], -1)
    state = with_data(state, qpos=qpos, qvel=np.zeros(state.data.qvel.shape))
    info = {**state.info, "base_pos": jnp.asarray(base_pos, jnp.float32), "base_quat": jnp.asarray(base_quat, jnp.float32)}
    return state.replace(info=info)


def food_event_layout(c, state):
    """Eight particles placed for the food bookkeeping (spec 5), per env:
    0, 1 within 3 cm of the mouth (1.5 and 2.5 cm): eaten; 2 at 3.5 cm: not eaten, and spilled (far from the
    spoon); 3, 4 above the scoop, 9.5 and 10.5 cm from the spoon's surface: kept and spilled; 5 on the right
    thigh and 6 on top of the head, 1 mm into the surface: first touches of the person (and spilled);
    7 stays in the scoop. Particles 0-4 are launched upward at 3 g dt, so after the five substeps of free fall
    they are back where they started (moving down at 2 g dt)."""
    env = c.env
    twins = twins_for(env.robot)
    qpos, qvel = np.array(state.data.qpos), np.array(state.data.qvel)
    for b in range(qpos.shape[0]):
        u = unbatch(state, b)
        m, d = mujoco_view(twins["female" if bool(u.info["female"]) else "male"], u)
        head = d.body("human_head").xmat.reshape(3, 3)
        mouth = d.site("mouth").xpos
        scoop = m.geom("spoon_scoop").id  # a box with the spoon's axes; +y is the open side
        centre, axes, half_y = d.geom_xpos[scoop], d.geom_xmat[scoop].reshape(3, 3), m.geom_size[scoop, 1]
        r = float(m.geom_size[m.geom("food_0").id][0])
        pos = [
            mouth + head @ (0.015 * np.array([-0.6, -0.8, 0.0])),
            mouth + head @ (0.025 * np.array([0.6, -0.8, 0.0])),
            mouth + head @ (0.035 * np.array([0.0, -1.0, 0.0])),
            centre + axes @ np.array([-0.01, half_y + r + 0.095, 0.0]),
            centre + axes @ np.array([0.01, half_y + r + 0.105, 0.0]),
        ]
        for geom in ("human_thigh_r", "human_head"):
            g = m.geom(geom).id
            pos.append(d.geom_xpos[g] + np.array([0.0, 0.0, m.geom_size[g, 0] + r - 0.001]))
        for i, p in enumerate(pos):
            a, v = env.food_qadr[i], env.food_dof[i]
            qpos[b, a : a + 7] = [*p, 1.0, 0.0, 0.0, 0.0]
            qvel[b, v : v + 6] = [0.0, 0.0, 3 * GRAVITY * env.dt if i < 5 else 0.0, 0.0, 0.0, 0.0]
    return with_data(state, qpos=qpos, qvel=qvel)


def spoon_face_distance(m, d) -> float:
    head = m.geom("human_head").id
    return min(mujoco.mj_geomDistance(m, d, m.geom(g).id, head, 0.5, None) for g in ("spoon_scoop", "spoon_handle"))


def press_on_face(c, state, speed):
    """Arm poses with the spoon just touching the face, moving toward the head's centre at `speed` (m/s,
    joint velocities by the Jacobian's pseudo-inverse); the person's limits are pinned to the current angles,
    so the head is held where it is. Returns the state and, per env, the action that keeps pushing (the
    arm's joint rates that move the spoon site toward the head, scaled to |a| <= 1)."""
    env = c.env
    twins = twins_for(env.robot)
    qpos, qvel = np.array(state.data.qpos), np.array(state.data.qvel)
    pushes, gaps = [], []
    for b in range(qpos.shape[0]):
        u = unbatch(state, b)
        m, d = mujoco_view(twins["female" if bool(u.info["female"]) else "male"], u)
        centre = d.geom_xpos[m.geom("human_head").id].copy()
        site = m.site("spoon").id
        normal = d.site_xpos[site] - centre
        normal /= np.linalg.norm(normal)
        radius = float(np.linalg.norm(d.site_xpos[site] - centre))
        q = qpos[b, env.r_qadr].copy()
        for _ in range(6):  # aim the spoon site along the normal until the spoon just touches
            q, jac = _reach(m, d, env, q, centre + normal * radius)
            radius -= spoon_face_distance(m, d)
        gaps.append(spoon_face_distance(m, d))
        pseudo = jac.T @ np.linalg.inv(jac @ jac.T + 1e-4 * np.eye(3))
        qpos[b, env.r_qadr] = q
        qvel[b] = 0.0
        qvel[b, env.r_dof] = pseudo @ (-normal * speed)
        push = pseudo @ -normal
        pushes.append(push / np.abs(push).max())
    h = jnp.asarray(qpos[:, env.h_qadr], jnp.float32)
    state = with_data(state, qpos=qpos, qvel=qvel)
    assert max(abs(g) for g in gaps) < 1e-3, f"the spoon did not reach the face: gaps {gaps}"
    return state.replace(info={**state.info, "human_lo": h, "human_hi": h}), np.array(pushes, np.float32)


def _reach(m, d, env, q, goal, iters=100):
    """Position IK of the spoon site (damped least squares, plain MuJoCo)."""
    site = m.site("spoon").id
    lo, hi = np.maximum(np.asarray(env.r_lo), -7.0), np.minimum(np.asarray(env.r_hi), 7.0)
    jacp = np.zeros((3, m.nv))
    for _ in range(iters):
        d.qpos[env.r_qadr] = q
        mujoco.mj_kinematics(m, d)
        mujoco.mj_comPos(m, d)
        mujoco.mj_jacSite(m, d, jacp, None, site)
        jac = jacp[:, env.r_dof]
        q = np.clip(q + jac.T @ np.linalg.solve(jac @ jac.T + 1e-4 * np.eye(3), goal - d.site_xpos[site]), lo, hi)
    d.qpos[env.r_qadr] = q
    mujoco.mj_kinematics(m, d)
    mujoco.mj_comPos(m, d)
    return q, jac


def twin_rollout(twins, state, b, actions, reward=None):
    """Run env b of a batched start state in its twin for len(actions) steps; returns per-step outputs."""
    from mjx_assist.parity.reward_ref import ReferenceReward

    u = unbatch(state, b)
    twin = load_into_twin(twins, u)
    ref = ReferenceReward(twin)
    out = []
    for a in actions:
        a_r, a_h = np.asarray(a["robot"][b]), np.asarray(a["human"][b])
        twin.step(a_r, a_h)
        terms = ref.after_step([a_r, a_h])
        q_r, q_h = twin.joint_angles()
        out.append({**terms, "q_robot": q_r, "q_human": q_h})
    return out


def batched(actions_np):
    return {"robot": jnp.asarray(actions_np["robot"], jnp.float32), "human": jnp.asarray(actions_np["human"], jnp.float32)}


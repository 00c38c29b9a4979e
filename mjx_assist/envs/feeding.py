"""The Assistive Gym feeding task in MJX: pure reset/step functions on a dataclass state.

One env step is 0.1 s: five 0.02 s physics substeps under the servo of `control.py`. Both agents act every
step; the reward is shared. Observations, reward terms and bookkeeping follow `shared/spec/feeding-task.md`
(sections 1, 4-8); deviations are listed in docs/fidelity.md.
"""

from __future__ import annotations

import contextlib
import math
from typing import Any

import jax
import jax.numpy as jnp
import mujoco
import numpy as np
from flax import struct
from mujoco import mjx
from mujoco.mjx._src import smooth, support

from mjx_assist.envs import control, geometry, mjx_patch, reward  # noqa: F401 (mjx_patch installs itself)
from mjx_assist.envs.init_bank import load_bank
from mjx_assist.envs.physics import make_physics
from mjx_assist.envs.robots import HUMAN_JOINTS, NUM_FOOD, ROBOT_JOINTS, robot_spec
from mjx_assist.envs.scene import load_model

EPISODE_STEPS = 200
MOUTH_RADIUS = 0.03  # a particle within 3 cm of the mouth target is eaten
SPILL_DISTANCE = 0.1  # a particle with no point of the spoon within 10 cm is spilled
FOOD_RADIUS = 0.005
# A particle counts as touching the person when its surface is within 1 mm of a body part.
TOUCH_TOLERANCE = 0.001
TASK_SUCCESS_FRACTION = 0.75
HEAD_INIT_RANGE = math.radians(30.0)
TREMOR_RANGE = math.radians(20.0)
IMPAIRMENTS = ("none", "limits", "weakness", "tremor")
HUMAN_MODES = ("active", "static")
# How the robot observation carries the arm angles: "wrapped" to [-pi, pi) as upstream (spec 6, 9.3), or
# "sincos", the sine and cosine of each, which stay continuous where Jaco's joints cross pi.
ROBOT_ANGLES = ("wrapped", "sincos")
# the float32 dot products of reset and step: "" leaves JAX's setting (on an H100 its default runs them in TF32,
# docs/benchmarks.md), "float32" makes them full float32, as the CPU parity suite checks the physics
PHYSICS_PRECISIONS = ("", "float32")
# Food status codes.
IN_PLAY, EATEN, SPILLED = 0, 1, 2


@struct.dataclass
class FeedingState:
    """One environment's state. `data` is the MJX physics state; `info` holds the episode's randomisation
    (gender, limits, tremor) and bookkeeping (step counter, food status); `metrics` this step's reward terms
    (weighted, summing to `reward`) and counts."""

    data: mjx.Data
    obs: dict[str, jax.Array]
    reward: jax.Array
    done: jax.Array
    metrics: dict[str, jax.Array]
    info: dict[str, Any]


class FeedingEnv:
    """`make_env(robot, human=...)` builds one. `reset(key)` and `step(state, action)` are pure, jitted once
    per env, and can be vmapped and jitted again; `action` is {"robot": (7,), "human": (4,)}."""

    episode_steps = EPISODE_STEPS  # every episode ends by this time limit, none earlier

    def __init__(
        self,
        robot: str,
        human: str = "active",
        weights: reward.RewardWeights | None = None,
        model_edit=None,
        robot_angles: str = "wrapped",
        impl: str = "jax",
        worlds: int | None = None,
        matmul_precision: str = "",
        warp_graph: str | None = None,
        warp_deterministic: bool = False,
    ):
        """`model_edit(mj_model)`, if given, changes both compiled scenes in place before they go to MJX
        (the benchmark uses it to measure what each physics setting costs). `robot_angles="sincos"` is a
        deliberate deviation from the spec (see ROBOT_ANGLES) for studying what the wrap costs a learner.
        `impl`: the physics backend, "jax" (MJX) or "warp" (MuJoCo Warp), which needs `worlds`, the most
        envs stepped together in one batched call (all seeds), to size its shared contact buffer
        (envs/physics.py); a call with more reports `metrics["overflow"]`. `warp_graph` (Warp only): how its
        kernels are launched from JAX (physics.WARP_GRAPHS; None: MJX's default), for measuring what each costs.
        `warp_deterministic` (Warp only): its kernels in Warp's run-to-run deterministic mode
        (physics.set_warp_determinism: one setting per process)."""
        if human not in HUMAN_MODES:
            raise ValueError(f"unknown human mode {human!r}; valid: {', '.join(HUMAN_MODES)}")
        if robot_angles not in ROBOT_ANGLES:
            raise ValueError(f"unknown robot_angles {robot_angles!r}; valid: {', '.join(ROBOT_ANGLES)}")
        if matmul_precision not in PHYSICS_PRECISIONS:
            raise ValueError(f"unknown matmul_precision {matmul_precision!r}; valid: '', 'float32'")
        self.matmul_precision = matmul_precision
        self.robot_angles = robot_angles
        self.robot = robot
        self.spec = robot_spec(robot)
        self.human_active = human == "active"
        self.weights = weights or reward.RewardWeights()
        self.mj_model = {g: load_model(robot, g) for g in ("male", "female")}
        if model_edit is not None:
            for mj in self.mj_model.values():
                model_edit(mj)
        m = self.mj_model["male"]
        self.dt = float(m.opt.timestep)

        self.physics = make_physics(impl, self.mj_model, worlds, warp_graph, warp_deterministic)
        self.impl, self.worlds, self.warp_deterministic = impl, worlds, warp_deterministic
        # Both genders compile to one structure; only some arrays differ. Keep the male tree and swap in the
        # female leaves per environment (under Warp they are per-world model arrays, which it batches).
        male, female = self.physics.models["male"], self.physics.models["female"]
        self._leaves_m, self._treedef = jax.tree_util.tree_flatten(male)
        self._leaves_f = jax.tree_util.tree_leaves(female)
        self._gender_leaves = tuple(
            i
            for i, (a, b) in enumerate(zip(self._leaves_m, self._leaves_f))
            if isinstance(a, jax.Array) and not np.array_equal(np.asarray(a), np.asarray(b))
        )

        def jnt(names):
            ids = [m.joint(n).id for n in names]
            return np.array(m.jnt_qposadr[ids]), np.array(m.jnt_dofadr[ids]), m.jnt_range[ids].T.copy()

        self.r_qadr, self.r_dof, (r_lo, r_hi) = jnt(ROBOT_JOINTS)
        self.h_qadr, self.h_dof, h_range = jnt(HUMAN_JOINTS)
        self.r_lo, self.r_hi = jnp.asarray(r_lo), jnp.asarray(r_hi)
        # The person's limits differ per episode (the `limits` impairment scales them): see info["human_lo"].
        self.h_range = jnp.asarray(h_range)
        self.act_r = np.array([m.actuator(n).id for n in ROBOT_JOINTS])
        self.act_h = np.array([m.actuator(n).id for n in HUMAN_JOINTS])
        food_j = [m.body(f"food_{i}").jntadr[0] for i in range(NUM_FOOD)]
        self.food_qadr = np.array(m.jnt_qposadr[food_j])
        self.food_dof = np.array(m.jnt_dofadr[food_j])
        self.food_body = np.array([m.body(f"food_{i}").id for i in range(NUM_FOOD)])
        self.site_spoon, self.site_ee, self.site_mouth = (m.site(n).id for n in ("spoon", "ee", "mouth"))
        self.body_head = m.body("human_head").id
        self.body_human = m.body("human_base").id
        self.ee_body = int(m.site_bodyid[self.site_ee])
        self.spoon_body = int(m.site_bodyid[self.site_spoon])
        self.body_base = m.body("robot_base").id

        names = [m.geom(i).name for i in range(m.ngeom)]
        gtype = np.asarray(m.geom_type)
        human_geoms = [i for i, n in enumerate(names) if n.startswith("human_")]
        self.touch_spheres = np.array([i for i in human_geoms if gtype[i] == mujoco.mjtGeom.mjGEOM_SPHERE])
        self.touch_capsules = np.array([i for i in human_geoms if gtype[i] == mujoco.mjtGeom.mjGEOM_CAPSULE])
        self.spoon_box, self.spoon_handle = m.geom("spoon_scoop").id, m.geom("spoon_handle").id
        # Contact bookkeeping for the force terms: which geoms are spoon, robot, person.
        self._is_spoon = jnp.asarray(np.isin(np.arange(m.ngeom), [self.spoon_box, self.spoon_handle]))
        self._is_robot = jnp.asarray(np.array([n.startswith("robot_") for n in names]))
        self._is_human = jnp.asarray(np.isin(np.arange(m.ngeom), human_geoms))

        bank = load_bank(robot)
        self.bank = {k: jnp.asarray(v) for k, v in bank.items()}
        self.bank_size = len(bank["female"])
        self._data0 = self.physics.data0
        # Where each part of the robot observation sits (spec 6; "sincos": 7 sines, then 7 cosines).
        n_ang = 14 if robot_angles == "sincos" else 7
        parts = [("spoon_pos", 3), ("spoon_quat", 4), ("spoon_to_mouth", 3), ("angles", n_ang),
                 ("head_pos", 3), ("head_quat", 4), ("spoon_force", 1)]
        ends = np.cumsum([n for _, n in parts])
        self.robot_obs_slices = {name: slice(int(e - n), int(e)) for (name, n), e in zip(parts, ends)}
        self.obs_size = {"robot": int(ends[-1]), "human": 23}
        self.action_size = {"robot": 7, "human": 4}
        # Jitted once per env: every program that resets or steps this env (a vmapped batch, a training loop,
        # an evaluation, eval_shape) reuses one trace of MJX and its batched form, instead of tracing the
        # physics again (several seconds each on a CPU). XLA inlines the call: the compiled program is the same.
        self.reset = jax.jit(self.reset)
        self.step = jax.jit(self.step)

    # ----------------------------------------------------------------------------------------------- model
    def model(self, info) -> mjx.Model:
        """The MJX model of one environment: its person's gender and its robot base pose, from `info`
        (traced, and batched under vmap). MJX does not move the children of mocap bodies, so the base pose
        is a per-environment model value instead."""
        leaves = list(self._leaves_m)
        for i in self._gender_leaves:
            leaves[i] = jnp.where(info["female"], self._leaves_f[i], self._leaves_m[i])
        m = jax.tree_util.tree_unflatten(self._treedef, leaves)
        return m.replace(
            body_pos=m.body_pos.at[self.body_base].set(info["base_pos"]),
            body_quat=m.body_quat.at[self.body_base].set(info["base_quat"]),
        )

    # ----------------------------------------------------------------------------------------------- reset
    def reset(self, key: jax.Array) -> FeedingState:
        with self._precision():
            return self._reset(key)

    def step(self, state: FeedingState, action: dict) -> FeedingState:
        with self._precision():
            return self._step(state, action)

    def _precision(self):
        """The context reset and step are traced in: float32 dot products if asked, else JAX's setting."""
        return jax.default_matmul_precision("float32") if self.matmul_precision else contextlib.nullcontext()

    def _reset(self, key: jax.Array) -> FeedingState:
        key_bank, key_imp, key_lim, key_head, key_trem = jax.random.split(key, 5)
        idx = jax.random.randint(key_bank, (), 0, self.bank_size)
        female = self.bank["female"][idx]
        impairment = jax.random.randint(key_imp, (), 0, len(IMPAIRMENTS))
        scale = jnp.where(impairment == 1, jax.random.uniform(key_lim, (), minval=0.5, maxval=1.0), 1.0)
        h_lo, h_hi = self.h_range[0] * scale, self.h_range[1] * scale
        head = jax.random.uniform(key_head, (3,), minval=-HEAD_INIT_RANGE, maxval=HEAD_INIT_RANGE)
        q_h = jnp.clip(jnp.concatenate([jnp.zeros(1), head]), h_lo, h_hi)
        tremor = jnp.where(
            impairment == 3, jax.random.uniform(key_trem, (4,), minval=-TREMOR_RANGE, maxval=TREMOR_RANGE), 0.0
        )

        d = self._data0
        # numpy indices, each once: a scatter XLA knows is unique (mjx_patch.py says why that matters on a GPU)
        qpos = (d.qpos.at[self.r_qadr].set(self.bank["arm_q"][idx], unique_indices=True)
                .at[self.h_qadr].set(q_h, unique_indices=True))
        food = self.bank["food_qpos"][idx]
        qpos = qpos.at[self.food_qadr[:, None] + np.arange(7)].set(food, unique_indices=True)
        d = d.replace(qpos=qpos, qvel=jnp.zeros_like(d.qvel))
        info = {
            "step": jnp.zeros((), jnp.int32),
            "female": female,
            "base_pos": self.bank["base_pos"][idx],
            "base_quat": geometry.yaw_quat(self.bank["base_yaw"][idx]),
            "impairment": impairment,
            "human_lo": h_lo,
            "human_hi": h_hi,
            "tremor": tremor,
            "human_target": q_h,
            "food_status": jnp.zeros(NUM_FOOD, jnp.int32),
            "food_hit": jnp.zeros(NUM_FOOD, bool),
            "eaten_total": jnp.zeros((), jnp.int32),
            "task_success": jnp.zeros(()),
            "total_force_on_human": jnp.zeros(()),
            "key": jax.random.fold_in(key, 1),
        }
        d = mjx.forward(self.model(info), d)
        forces = self._contact_forces(d)
        metrics = {k: jnp.zeros(()) for k in (*reward.TERMS, "eaten", "spilled", "hit")}
        metrics["overflow"] = self.physics.overflow(d).astype(jnp.float32)
        return FeedingState(d, self._observe(d, forces), jnp.zeros(()), jnp.zeros((), bool), metrics, info)

    # ------------------------------------------------------------------------------------------------ step
    def _step(self, state: FeedingState, action: dict) -> FeedingState:
        a_r, a_h = self._check_action(action)
        info, d = state.info, state.data
        m = self.model(info)

        q_r, q_h = d.qpos[self.r_qadr], d.qpos[self.h_qadr]
        target_r = control.anchored_target(q_r, a_r, self.r_lo, self.r_hi)
        h_lo, h_hi = info["human_lo"], info["human_hi"]
        internal = info["human_target"]
        if self.human_active:
            tremor_on = info["impairment"] == 3
            internal = jnp.where(tremor_on, control.tremor_target(internal, a_h, h_lo, h_hi), internal)
            sign = jnp.where(info["step"] % 2 == 0, 1.0, -1.0)
            target_h = jnp.where(
                tremor_on, internal + info["tremor"] * sign, control.anchored_target(q_h, a_h, h_lo, h_hi)
            )
        else:
            target_h = internal  # a static person holds the head where the episode started

        def substep(d, _):
            # inertia, bias and contact forces as computed at the start of the previous substep. PyBullet solves
            # its motors together with the contacts, so a steady load (food in the scoop) does not move a held
            # joint; feeding the last contact forces forward does the same here (without it the food turned
            # the wrist roll by 1 mrad per step, measured against the PyBullet twin).
            full = self.physics.full_m(m, d)
            bias = d.qfrc_bias - d.qfrc_passive - d.qfrc_constraint
            tau_r, tau_h = (
                control.servo_torque(target, d.qpos[qadr], d.qvel[dof], full[np.ix_(dof, dof)], bias[dof], self.dt)
                for target, qadr, dof in ((target_r, self.r_qadr, self.r_dof), (target_h, self.h_qadr, self.h_dof))
            )
            d = d.replace(ctrl=d.ctrl.at[self.act_r].set(tau_r, unique_indices=True)
                          .at[self.act_h].set(tau_h, unique_indices=True))
            d = mjx.step(m, d)
            lost = self.physics.overflow(d)
            d = self._clamp_joints(d, h_lo, h_hi)
            return d, (self._touching_person(m, d), lost)

        d, (touching, lost) = jax.lax.scan(substep, d, None, length=control.SUBSTEPS)
        touched = touching.any(axis=0)
        # mjx.step leaves positions of the substep's start; observe the state it ended in, as upstream does
        d = mjx.kinematics(m, d)
        forces = self._contact_forces(d)
        obs = self._observe(d, forces)

        # Food bookkeeping, in upstream's order: eaten first, else spilled; then first touches of the person.
        food_pos = d.xpos[self.food_body]
        food_vel = d.qvel[self.food_dof[:, None] + np.arange(3)]
        mouth = d.site_xpos[self.site_mouth]
        status = info["food_status"]
        in_play = status == IN_PLAY
        eaten = in_play & (jnp.linalg.norm(food_pos - mouth, axis=-1) < MOUTH_RADIUS)
        spilled = in_play & ~eaten & (self._spoon_distance(m, d, food_pos) - FOOD_RADIUS > SPILL_DISTANCE)
        new_hit = touched & ~info["food_hit"] & (status != EATEN)
        status = jnp.where(eaten, EATEN, jnp.where(spilled, SPILLED, status))
        d = self._teleport(d, eaten, info["key"], info["step"])

        n_eaten, n_spilled, n_hit = (x.sum().astype(jnp.float32) for x in (eaten, spilled, new_hit))
        actions = jnp.concatenate([action["robot"], action["human"]]) if self.human_active else action["robot"]
        terms = reward.raw_terms(
            spoon_to_mouth=jnp.linalg.norm(mouth - d.site_xpos[self.site_spoon]),
            action=jnp.asarray(actions, jnp.float32),
            ee_speed=jnp.linalg.norm(self._ee_velocity(m, d)),
            force_robot=forces[0],
            force_spoon=forces[1],
            n_eaten=n_eaten,
            n_spilled=n_spilled,
            n_hit=n_hit,
            eaten_speed_sum=jnp.sum(jnp.where(eaten, jnp.linalg.norm(food_vel, axis=-1), 0.0)),
        )
        metrics = reward.weighted(terms, self.weights)
        rew = sum(metrics.values())
        # 1 where the physics lost contacts or constraint rows this step (Warp's buffers too small): an error
        # for whoever steps the env (tests, the training driver), never a silent change of the physics
        metrics.update(eaten=n_eaten, spilled=n_spilled, hit=n_hit, overflow=lost.any().astype(jnp.float32))

        step = info["step"] + 1
        eaten_total = info["eaten_total"] + eaten.sum()
        info = {
            **info,
            "step": step,
            "human_target": internal,
            "food_status": status,
            "food_hit": info["food_hit"] | new_hit,
            "eaten_total": eaten_total,
            "task_success": (eaten_total >= math.ceil(TASK_SUCCESS_FRACTION * NUM_FOOD)).astype(jnp.float32),
            "total_force_on_human": forces[0] + forces[1],
        }
        return FeedingState(d, obs, rew, step >= EPISODE_STEPS, metrics, info)

    def render(self, state: FeedingState, width: int = 640, height: int = 480) -> np.ndarray:
        """An RGB frame (height, width, 3) of one unbatched state, drawn offscreen by mujoco.Renderer."""
        from mjx_assist.envs.render import StateRenderer

        key = (width, height)
        if getattr(self, "_renderer_size", None) != key:
            self._renderer = StateRenderer(self, width, height)
            self._renderer_size = key
        return self._renderer(state)

    # ------------------------------------------------------------------------------------------- internals
    def _check_action(self, action):
        if not isinstance(action, dict) or set(action) != {"robot", "human"}:
            raise ValueError('action must be a dict with keys "robot" and "human"')
        a_r, a_h = jnp.asarray(action["robot"]), jnp.asarray(action["human"])
        for name, a in (("robot", a_r), ("human", a_h)):
            if a.shape != (self.action_size[name],):
                raise ValueError(f"{name} action must have shape ({self.action_size[name]},), got {a.shape}")
        return a_r, a_h

    def _clamp_joints(self, d, h_lo, h_hi):
        """Joint limits as hard clamps (upstream resets the person's joints to their limits each substep)."""
        qpos, qvel = d.qpos, d.qvel
        for qadr, dof, lo, hi in ((self.r_qadr, self.r_dof, self.r_lo, self.r_hi), (self.h_qadr, self.h_dof, h_lo, h_hi)):
            q = qpos[qadr]
            out = (q < lo) | (q > hi)
            qpos = qpos.at[qadr].set(jnp.clip(q, lo, hi), unique_indices=True)  # numpy indices, each once
            qvel = qvel.at[dof].set(jnp.where(out, 0.0, qvel[dof]), unique_indices=True)
        return d.replace(qpos=qpos, qvel=qvel)

    def _touching_person(self, m, d):
        """(8,) bool: which particles touch a body part of the person this substep."""
        p = d.xpos[self.food_body][:, None, :]
        size = m.geom_size
        sph = jnp.linalg.norm(p - d.geom_xpos[self.touch_spheres], axis=-1) - size[self.touch_spheres, 0]
        caps = self.touch_capsules
        axis = d.geom_xmat[caps][:, :, 2]
        half = size[caps, 1:2]
        a, b = d.geom_xpos[caps] - axis * half, d.geom_xpos[caps] + axis * half
        cap = geometry.point_segment_distance(p, a, b) - size[caps, 0]
        dist = jnp.minimum(sph.min(axis=1), cap.min(axis=1))
        return dist - FOOD_RADIUS < TOUCH_TOLERANCE

    def _spoon_distance(self, m, d, p):
        """Distance from points p to the spoon's surface (scoop box and handle capsule)."""
        box = geometry.point_box_distance(p, d.geom_xpos[self.spoon_box], d.geom_xmat[self.spoon_box], m.geom_size[self.spoon_box])
        h = self.spoon_handle
        axis, half, radius = d.geom_xmat[h][:, 2], m.geom_size[h, 1], m.geom_size[h, 0]
        handle = geometry.point_segment_distance(p, d.geom_xpos[h] - axis * half, d.geom_xpos[h] + axis * half) - radius
        return jnp.minimum(box, jnp.maximum(handle, 0.0))

    def _contact_forces(self, d):
        """(robot on person, spoon on person): summed normal forces of this substep's contacts."""
        force, g1, g2 = self.physics.frictionless_contacts(d)
        human = self._is_human[g1] | self._is_human[g2]
        spoon = (self._is_spoon[g1] | self._is_spoon[g2]) & human
        robot = (self._is_robot[g1] | self._is_robot[g2]) & human
        return jnp.stack([jnp.sum(force * robot), jnp.sum(force * spoon)])

    def _ee_velocity(self, m, d):
        # the Jacobian reads the subtree centres of mass, so bring them up to the final positions too
        jacp, _ = support.jac(m, smooth.com_pos(m, d), d.site_xpos[self.site_ee], self.ee_body)
        return d.qvel @ jacp

    def _teleport(self, d, eaten, key, step):
        """Eaten particles leave play: moved to U(1000, 2000)^3 and stopped, as upstream."""
        far = jax.random.uniform(jax.random.fold_in(key, step), (NUM_FOOD, 3), minval=1000.0, maxval=2000.0)
        pos_idx = self.food_qadr[:, None] + np.arange(3)
        vel_idx = self.food_dof[:, None] + np.arange(6)
        qpos = d.qpos.at[pos_idx].set(jnp.where(eaten[:, None], far, d.qpos[pos_idx]), unique_indices=True)
        qvel = d.qvel.at[vel_idx].set(jnp.where(eaten[:, None], 0.0, d.qvel[vel_idx]), unique_indices=True)
        return d.replace(qpos=qpos, qvel=qvel)

    def _observe(self, d, forces) -> dict[str, jax.Array]:
        base_pos, base_quat = d.xpos[self.body_base], d.xquat[self.body_base]
        r_pos = base_pos + geometry.quat_to_mat(base_quat) @ jnp.asarray(self.spec.obs_frame_offset)
        h_pos, h_quat = d.xpos[self.body_human], d.xquat[self.body_human]
        # the spoon site sits at the spoon body's origin with its axes
        spoon_pos, spoon_quat = d.site_xpos[self.site_spoon], d.xquat[self.spoon_body]
        head_pos, head_quat = d.xpos[self.body_head], d.xquat[self.body_head]
        mouth = d.site_xpos[self.site_mouth]

        def frame_obs(fpos, fquat):
            sp, sq = geometry.in_frame(fpos, fquat, spoon_pos, spoon_quat)
            hp, hq = geometry.in_frame(fpos, fquat, head_pos, head_quat)
            rel = geometry.in_frame(fpos, fquat, spoon_pos) - geometry.in_frame(fpos, fquat, mouth)
            return sp, geometry.wxyz_to_xyzw(sq), rel, hp, geometry.wxyz_to_xyzw(hq)

        sp, sq, rel, hp, hq = frame_obs(r_pos, base_quat)
        q_r = d.qpos[self.r_qadr]
        if self.robot_angles == "sincos":
            angles = jnp.concatenate([jnp.sin(q_r), jnp.cos(q_r)])
        else:
            angles = (q_r + jnp.pi) % (2 * jnp.pi) - jnp.pi
        robot = jnp.concatenate([sp, sq, rel, angles, hp, hq, forces[1:2]])
        sp, sq, rel, hp, hq = frame_obs(h_pos, h_quat)
        human = jnp.concatenate([sp, sq, rel, d.qpos[self.h_qadr], hp, hq, forces[0:1], forces[1:2]])
        return {"robot": robot.astype(jnp.float32), "human": human.astype(jnp.float32)}

"""The PyBullet twin of one feeding scene: the MJX env's own model, loaded into a PyBullet DIRECT client.

The robot (spoon included), the person and the eight food particles come from `scene.load_model(robot,
gender)` through `urdf.subtree_urdf`, so the two engines share one description. Collisions mirror MuJoCo's
pairs, contype/conaffinity and friction; food also collides with every body part of the person, as upstream
(the MJX port only measures the distance to those, see docs/fidelity.md). Stepping follows spec 1.1 on
PyBullet's own position motors; per-body gravity (spec 9.1) is emulated by a weight force on each particle.

States are exchanged in MuJoCo's layout (qpos, qvel of the compiled model), which is how the parity tests
copy an MJX state into the twin and compare them.
"""

from __future__ import annotations

import itertools
import math
import pathlib
import tempfile

import mujoco
import numpy as np
import pybullet as pb

from mjx_assist.envs.robots import HUMAN_JOINTS, NUM_FOOD, ROBOT_JOINTS
from mjx_assist.envs.scene import load_model
from mjx_assist.parity.urdf import quat_to_mat, subtree_urdf

# Spec 1.1, read from the spec rather than from the env's control module, so the twin checks it.
ACTION_SCALE = 0.05
SUBSTEPS = 5
POSITION_GAIN = 0.025
VELOCITY_GAIN = 1.0
MAX_FORCE = 1.0
GRAVITY = 9.81


def _wxyz_to_xyzw(q):
    return [q[1], q[2], q[3], q[0]]


def _xyzw_to_wxyz(q):
    return [q[3], q[0], q[1], q[2]]


class Twin:
    """One PyBullet scene. `set_state` copies an MJX state in, `step` advances one env step (0.1 s) under the
    control law of spec 1.1, `get_state` reads the state back; `link_pose` / `link_velocity` and `client`,
    `robot`, `human`, `food` serve queries (the reference reward)."""

    def __init__(self, robot: str, gender: str = "male"):
        self.m = m = load_model(robot, gender)
        self.robot_name, self.gender = robot, gender
        self.client = pb.connect(pb.DIRECT)
        pb.setGravity(0, 0, 0, physicsClientId=self.client)
        pb.setTimeStep(float(m.opt.timestep), physicsClientId=self.client)
        self.dt = float(m.opt.timestep)

        human_geoms = {g for g in range(m.ngeom) if m.geom(g).name.startswith("human_")}
        food_geoms = {m.geom(f"food_{i}").id for i in range(NUM_FOOD)}
        self._pairs = _colliding_pairs(m) | {(f, h) for f in food_geoms for h in human_geoms}
        colliding = {g for pair in self._pairs for g in pair}

        self._dir = tempfile.TemporaryDirectory(prefix="mjx_assist_twin_")
        flags = pb.URDF_USE_INERTIA_FROM_FILE
        self.trees = {}
        self.ids = {}

        def load(root, fixed):
            tree = subtree_urdf(m, root, colliding)
            path = pathlib.Path(self._dir.name) / f"{root}.urdf"
            path.write_text(tree.urdf)
            body = pb.loadURDF(str(path), useFixedBase=fixed, flags=flags, physicsClientId=self.client)
            self.trees[body] = tree
            self.ids[body] = _link_ids(body, self.client)
            return body

        self.robot = load("robot_base", True)
        self.human = load("human_base", True)
        self.food = [load(f"food_{i}", False) for i in range(NUM_FOOD)]
        # the person stays where the model puts it
        hb = m.body("human_base").id
        pb.resetBasePositionAndOrientation(
            self.human, m.body_pos[hb], _wxyz_to_xyzw(m.body_quat[hb]), physicsClientId=self.client
        )

        self._geom_owner = {}  # MuJoCo geom id -> (PyBullet body, link index)
        for body, tree in self.trees.items():
            for g, name in tree.geom_links.items():
                self._geom_owner[g] = (body, self.ids[body][name])
        self._setup_collisions()

        def joints(body, names):
            return np.array([self.ids[body][n + "::joint"] for n in names])

        self.r_joints, self.h_joints = joints(self.robot, ROBOT_JOINTS), joints(self.human, HUMAN_JOINTS)
        r_ids, h_ids = ([m.joint(n).id for n in names] for names in (ROBOT_JOINTS, HUMAN_JOINTS))
        self.r_qadr, self.r_dof = m.jnt_qposadr[r_ids], m.jnt_dofadr[r_ids]
        self.h_qadr, self.h_dof = m.jnt_qposadr[h_ids], m.jnt_dofadr[h_ids]
        food_j = [m.body(f"food_{i}").jntadr[0] for i in range(NUM_FOOD)]
        self.food_qadr, self.food_dof = m.jnt_qposadr[food_j], m.jnt_dofadr[food_j]
        self.food_mass = np.array([m.body_mass[m.body(f"food_{i}").id] for i in range(NUM_FOOD)])
        # Robot limits as PyBullet reports them from the URDF (spec 1.1: "unlimited" joints use +-1e10).
        info = [pb.getJointInfo(self.robot, int(j), physicsClientId=self.client) for j in self.r_joints]
        self.r_lo = np.array([i[8] if i[8] < i[9] else -1e10 for i in info])
        self.r_hi = np.array([i[9] if i[8] < i[9] else 1e10 for i in info])
        self.h_lo, self.h_hi = np.array([self.trees[self.human].joints[n] for n in HUMAN_JOINTS]).T
        # PyBullet motorises every joint by default; the control law sets the motors it wants each step.
        for body, idx in ((self.robot, self.r_joints), (self.human, self.h_joints)):
            pb.setJointMotorControlArray(
                body, idx, pb.VELOCITY_CONTROL, forces=[0.0] * len(idx), physicsClientId=self.client
            )

    # ------------------------------------------------------------------------------------------- queries
    def link(self, body: int, name: str) -> int:
        return self.ids[body][name]

    def site_link(self, site: str) -> tuple[int, int]:
        """(body, link index) of a MuJoCo site: spoon, ee, mouth."""
        s = self.m.site(site).id
        for body, tree in self.trees.items():
            if s in tree.site_links:
                return body, self.ids[body][tree.site_links[s]]
        raise KeyError(site)

    def geom_link(self, geom: str) -> tuple[int, int]:
        return self._geom_owner[self.m.geom(geom).id]

    def link_pose(self, body: int, link: int):
        """World position and (x, y, z, w) quaternion of a link's URDF frame."""
        s = pb.getLinkState(body, link, computeForwardKinematics=True, physicsClientId=self.client)
        return np.array(s[4]), np.array(s[5])

    def link_velocity(self, body: int, link: int) -> np.ndarray:
        """World linear velocity of a link's centre of mass (the frame origin of a massless link)."""
        s = pb.getLinkState(body, link, computeLinkVelocity=True, computeForwardKinematics=True, physicsClientId=self.client)
        return np.array(s[6])

    # --------------------------------------------------------------------------------------------- state
    def set_state(self, qpos, qvel, base_pos, base_quat, human_lo=None, human_hi=None):
        """Copy a MuJoCo-layout state in: arm and head angles and rates, the robot base pose (position and
        MuJoCo quaternion w, x, y, z) and the food particles' free joints; and the person's (scaled)
        joint limits of this episode."""
        qpos, qvel = np.asarray(qpos, float), np.asarray(qvel, float)
        c = self.client
        pb.resetBasePositionAndOrientation(self.robot, base_pos, _wxyz_to_xyzw(base_quat), physicsClientId=c)
        for body, joints, qadr, dof in (
            (self.robot, self.r_joints, self.r_qadr, self.r_dof),
            (self.human, self.h_joints, self.h_qadr, self.h_dof),
        ):
            for j, a, v in zip(joints, qadr, dof):
                pb.resetJointState(body, int(j), qpos[a], qvel[v], physicsClientId=c)
        for body, a, v in zip(self.food, self.food_qadr, self.food_dof):
            quat = qpos[a + 3 : a + 7]
            # MuJoCo's free-joint angular velocity is in the body frame, PyBullet's in the world frame
            omega = quat_to_mat(quat) @ qvel[v + 3 : v + 6]
            pb.resetBasePositionAndOrientation(body, qpos[a : a + 3], _wxyz_to_xyzw(quat), physicsClientId=c)
            pb.resetBaseVelocity(body, qvel[v : v + 3], omega, physicsClientId=c)
        if human_lo is not None:
            self.h_lo, self.h_hi = np.asarray(human_lo, float), np.asarray(human_hi, float)

    def get_state(self) -> tuple[np.ndarray, np.ndarray]:
        """(qpos, qvel) in MuJoCo's layout; joints the twin does not have keep the model's defaults."""
        qpos, qvel = self.m.qpos0.copy(), np.zeros(self.m.nv)
        c = self.client
        for body, joints, qadr, dof in (
            (self.robot, self.r_joints, self.r_qadr, self.r_dof),
            (self.human, self.h_joints, self.h_qadr, self.h_dof),
        ):
            for s, a, v in zip(pb.getJointStates(body, joints.tolist(), physicsClientId=c), qadr, dof):
                qpos[a], qvel[v] = s[0], s[1]
        for body, a, v in zip(self.food, self.food_qadr, self.food_dof):
            pos, quat = pb.getBasePositionAndOrientation(body, physicsClientId=c)
            lin, ang = pb.getBaseVelocity(body, physicsClientId=c)
            quat = np.array(_xyzw_to_wxyz(quat))
            qpos[a : a + 3], qpos[a + 3 : a + 7] = pos, quat
            qvel[v : v + 3], qvel[v + 3 : v + 6] = lin, quat_to_mat(quat).T @ np.array(ang)
        return qpos, qvel

    def joint_angles(self) -> tuple[np.ndarray, np.ndarray]:
        c = self.client
        r = np.array([s[0] for s in pb.getJointStates(self.robot, self.r_joints.tolist(), physicsClientId=c)])
        h = np.array([s[0] for s in pb.getJointStates(self.human, self.h_joints.tolist(), physicsClientId=c)])
        return r, h

    # ---------------------------------------------------------------------------------------------- step
    def step(self, action_robot, action_human):
        """One env step: targets re-anchored to the measured angles (spec 1.1 steps 1-3), PyBullet position
        motors (step 4), five physics substeps, each followed by the person's limit clamp (step 5)."""
        q_r, q_h = self.joint_angles()
        c = self.client
        for body, joints, q, a, lo, hi in (
            (self.robot, self.r_joints, q_r, action_robot, self.r_lo, self.r_hi),
            (self.human, self.h_joints, q_h, action_human, self.h_lo, self.h_hi),
        ):
            n = len(joints)
            pb.setJointMotorControlArray(
                body,
                joints.tolist(),
                pb.POSITION_CONTROL,
                targetPositions=anchored_target(q, a, lo, hi).tolist(),
                targetVelocities=[0.0] * n,
                positionGains=[POSITION_GAIN] * n,
                velocityGains=[VELOCITY_GAIN] * n,
                forces=[MAX_FORCE] * n,
                physicsClientId=c,
            )
        for _ in range(SUBSTEPS):
            for body, mass in zip(self.food, self.food_mass):
                pos, _ = pb.getBasePositionAndOrientation(body, physicsClientId=c)
                pb.applyExternalForce(body, -1, (0.0, 0.0, -mass * GRAVITY), pos, pb.WORLD_FRAME, physicsClientId=c)
            pb.stepSimulation(physicsClientId=c)
            self._clamp_person()

    def _clamp_person(self):
        c = self.client
        states = pb.getJointStates(self.human, self.h_joints.tolist(), physicsClientId=c)
        for j, s, lo, hi in zip(self.h_joints, states, self.h_lo, self.h_hi):
            if s[0] < lo or s[0] > hi:
                pb.resetJointState(self.human, int(j), min(max(s[0], lo), hi), 0.0, physicsClientId=c)

    def close(self):
        if self.client is not None and pb.isConnected(self.client):
            pb.disconnect(self.client)
        self.client = None
        self._dir.cleanup()

    # ------------------------------------------------------------------------------------------ internals
    def _setup_collisions(self):
        """Nothing collides except the MuJoCo pairs, each with MuJoCo's friction: PyBullet multiplies the two
        links' coefficients, so each gets the square root of its geom's; a geom that MuJoCo only lets touch
        frictionlessly (condim 1) gets none."""
        c = self.client
        for body in self.trees:
            for link in [-1, *range(pb.getNumJoints(body, physicsClientId=c))]:
                pb.setCollisionFilterGroupMask(body, link, 0, 0, physicsClientId=c)
        frictionless = {g for g in range(self.m.ngeom) if self.m.geom_condim[g] == 1}
        for g1, g2 in self._pairs:
            (b1, l1), (b2, l2) = self._geom_owner[g1], self._geom_owner[g2]
            pb.setCollisionFilterPair(b1, b2, l1, l2, 1, physicsClientId=c)
        pair_condim = {}
        for i in range(self.m.npair):
            for g in (self.m.pair_geom1[i], self.m.pair_geom2[i]):
                pair_condim.setdefault(int(g), set()).add(int(self.m.pair_dim[i]))
        for g, (body, link) in self._geom_owner.items():
            only_frictionless = g in frictionless or (pair_condim.get(g) == {1} and not self.m.geom_conaffinity[g])
            mu = 0.0 if only_frictionless else math.sqrt(self.m.geom_friction[g, 0])
            pb.changeDynamics(body, link, lateralFriction=mu, physicsClientId=c)


def anchored_target(q, action, lo, hi):
    """Spec 1.1 step 3, literally: five increments of 0.05 a, each dropped at the limit it would cross (the
    angle is then set to that limit)."""
    q = np.array(q, float)
    delta = ACTION_SCALE * np.clip(np.asarray(action, float), -1.0, 1.0)
    for _ in range(SUBSTEPS):
        nxt = q + delta
        q = np.where(nxt < lo, lo, np.where(nxt > hi, hi, nxt))
    return q


def _colliding_pairs(m: mujoco.MjModel) -> set[tuple[int, int]]:
    """Geom pairs MuJoCo collides: explicit <pair>s and contype/conaffinity matches of different bodies
    (MuJoCo's parent-child filter is irrelevant here: all such geoms hang off the world)."""
    pairs = {(int(a), int(b)) for a, b in zip(m.pair_geom1, m.pair_geom2)}
    for a, b in itertools.combinations(range(m.ngeom), 2):
        if m.geom_bodyid[a] == m.geom_bodyid[b] or m.geom_bodyid[a] == 0 or m.geom_bodyid[b] == 0:
            continue
        if (m.geom_contype[a] & m.geom_conaffinity[b]) or (m.geom_contype[b] & m.geom_conaffinity[a]):
            pairs.add((a, b))
    return pairs


def _link_ids(body: int, client: int) -> dict[str, int]:
    """Link name -> index (the base is -1), and "<joint name>::joint" -> joint index."""
    ids = {pb.getBodyInfo(body, physicsClientId=client)[0].decode(): -1}
    for j in range(pb.getNumJoints(body, physicsClientId=client)):
        info = pb.getJointInfo(body, j, physicsClientId=client)
        ids[info[12].decode()] = j
        ids[info[1].decode() + "::joint"] = j
    return ids

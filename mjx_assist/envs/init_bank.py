"""The bank of initial states: robot base pose, arm angles and settled food, precomputed with plain MuJoCo.

Upstream solves IK (and, for the free-standing robots, a 50-candidate base-pose search) at every reset and
then lets the food settle for 25 physics steps. Neither belongs in a batched JAX reset, so this module does
both offline, once per robot, and ships the results as `assets/init_bank_<robot>.npz`. A reset then draws
one entry. Run `python -m mjx_assist.envs.init_bank --robot all` to regenerate.
"""

from __future__ import annotations

import argparse
import math
import time

import mujoco
import numpy as np

from mjx_assist.envs.robots import NUM_FOOD, ROBOT_JOINTS, ROBOTS, RobotSpec, robot_spec, rpy_to_matrix
from mjx_assist.envs.scene import ASSETS, load_model

SETTLE_STEPS = 25
SETTLE_REFINE = 10
EE_TARGET = np.array([-0.15, -0.65, 1.15])
# Food spawn: a 2x2x2 grid of touching spheres, world-frame offsets from the spoon origin.
FOOD_GRID = np.array([[x, y, z] for x in (-0.005, 0.005) for y in (0.0, 0.01) for z in (0.01, 0.02)])


def bank_path(robot: str):
    return ASSETS / f"init_bank_{robot}.npz"


class _Arm:
    """Index bookkeeping and IK for the 7 controlled joints of one compiled scene."""

    def __init__(self, m: mujoco.MjModel, spec: RobotSpec):
        self.m, self.spec = m, spec
        self.d = mujoco.MjData(m)
        jids = [m.joint(n).id for n in ROBOT_JOINTS]
        self.qadr = m.jnt_qposadr[jids]
        self.dofadr = m.jnt_dofadr[jids]
        lo, hi = m.jnt_range[jids].T.copy()
        # IK seeds and steps stay in a finite box: unlimited PR2 rolls and Jaco's +-2 pi joints use one turn.
        lo, hi = np.maximum(lo, -math.pi), np.minimum(hi, math.pi)
        lo = np.where(m.jnt_range[jids, 0] > -math.pi, m.jnt_range[jids, 0], lo)
        hi = np.where(m.jnt_range[jids, 1] < math.pi, m.jnt_range[jids, 1], hi)
        mid, half = (lo + hi) / 2, (hi - lo) / 2 * spec.ik_range_scale
        self.lo, self.hi = mid - half, mid + half
        self.ee = m.site("ee").id
        self.base = m.body("robot_base").id

    def set_base(self, pos, yaw):
        self.m.body_pos[self.base] = pos
        self.m.body_quat[self.base] = [math.cos(yaw / 2), 0, 0, math.sin(yaw / 2)]

    def fk(self, q):
        self.d.qpos[self.qadr] = q
        mujoco.mj_kinematics(self.m, self.d)
        mujoco.mj_comPos(self.m, self.d)  # the Jacobians read cdof
        return self.d.site_xpos[self.ee].copy(), self.d.site_xmat[self.ee].reshape(3, 3).copy()

    def ik(self, q0, p_goal, r_goal=None, iters=100, damping=0.05):
        """Damped least squares toward a position (and orientation); returns (q, pos err, rot err)."""
        q = q0.copy()
        jacp, jacr = np.zeros((3, self.m.nv)), np.zeros((3, self.m.nv))
        for _ in range(iters):
            p, r = self.fk(q)
            e = p_goal - p
            if r_goal is not None:
                # rotation error as the axis-angle vector of r_goal r^T
                er = r_goal @ r.T
                e = np.concatenate([e, 0.5 * np.array([er[2, 1] - er[1, 2], er[0, 2] - er[2, 0], er[1, 0] - er[0, 1]])])
            mujoco.mj_jacSite(self.m, self.d, jacp, jacr, self.ee)
            jac = jacp[:, self.dofadr] if r_goal is None else np.vstack([jacp, jacr])[:, self.dofadr]
            dq = jac.T @ np.linalg.solve(jac @ jac.T + damping**2 * np.eye(len(e)), e)
            q = np.clip(q + np.clip(dq, -0.3, 0.3), self.lo, self.hi)
        p, r = self.fk(q)
        rot_err = 0.0 if r_goal is None else _rot_angle(r_goal @ r.T)
        return q, float(np.linalg.norm(p_goal - p)), rot_err

    def manipulability(self, q):
        self.fk(q)
        jacp = np.zeros((3, self.m.nv))
        mujoco.mj_jacSite(self.m, self.d, jacp, None, self.ee)
        jac = jacp[:, self.dofadr]
        return float(np.sqrt(max(np.linalg.det(jac @ jac.T), 0.0)))


def _rot_angle(r):
    return float(math.acos(np.clip((np.trace(r) - 1) / 2, -1.0, 1.0)))


def _overlaps_scene(m, d, robot_geoms, other_geoms) -> bool:
    """True if a robot or spoon geom penetrates the person or the table."""
    mujoco.mj_forward(m, d)
    for g1 in robot_geoms:
        for g2 in other_geoms:
            if mujoco.mj_geomDistance(m, d, g1, g2, 0.05, None) < 0.0:
                return True
    return False


def _geom_groups(m):
    def subtree(body_name):
        root = m.body(body_name).id
        bodies = {root}
        for b in range(m.nbody):
            p = b
            while p > 0:
                if p in bodies:
                    bodies.add(b)
                    break
                p = m.body_parentid[p]
        return [g for g in range(m.ngeom) if m.geom_bodyid[g] in bodies and m.geom_type[g] != mujoco.mjtGeom.mjGEOM_PLANE]

    robot = subtree("robot_base")
    # The wheelchair here is a drawing, not upstream's collision hull, so it is not checked.
    others = subtree("human_base") + [m.geom("table_top").id]
    return robot, others


def _solve_entry(arm: _Arm, rng, mouth) -> tuple | None:
    spec = arm.spec
    r_goal = rpy_to_matrix(spec.ee_rpy)
    p_ee = EE_TARGET + rng.uniform(-0.05, 0.05, 3)
    if spec.base_offset is None:
        arm.set_base(spec.mount_pos, spec.mount_yaw)
        for restart in range(1000):
            q, ep, er = arm.ik(rng.uniform(arm.lo, arm.hi), p_ee, r_goal)
            if ep < spec.ik_tol and er < spec.ik_tol:
                return np.array(spec.mount_pos), spec.mount_yaw, q
        return None
    best = None
    for _ in range(50):
        obs_pos = np.array([-0.85, -0.4, 0.0]) + spec.base_offset + [rng.uniform(-0.5, 0), rng.uniform(-0.5, 0.5), 0]
        yaw = math.radians(rng.uniform(-30, 30))
        # the mocap body is the URDF base link; the sampled pose is that of the obs (PyBullet base) frame
        off = np.array(spec.obs_frame_offset)
        rz = rpy_to_matrix((0, 0, yaw))
        base_pos = obs_pos - rz @ off
        arm.set_base(base_pos, yaw)
        q0 = (arm.lo + arm.hi) / 2 + rng.uniform(-0.3, 0.3, 7)
        q1, e1, r1 = arm.ik(q0, p_ee, r_goal)
        if e1 >= spec.ik_tol or r1 >= spec.ik_tol:
            continue
        _, e2, _ = arm.ik(q0, mouth)
        if e2 >= spec.ik_tol:
            continue
        _, e3, r3 = arm.ik(q0, mouth, r_goal)
        score = (int(e3 < spec.ik_tol and r3 < spec.ik_tol), arm.manipulability(q1))
        if best is None or score > best[0]:
            best = (score, base_pos, yaw, q1)
    if best is None:
        return None
    return best[1], best[2], best[3]


def _settle_food(m, d, arm: _Arm) -> np.ndarray | None:
    """Spawn the food grid above the scoop and run the 25 settling steps; None if a particle falls out."""
    spoon = m.site("spoon").id
    food_q = [m.jnt_qposadr[m.body(f"food_{i}").jntadr[0]] for i in range(NUM_FOOD)]
    mujoco.mj_forward(m, d)
    p0 = d.site_xpos[spoon].copy()
    d.qvel[:] = 0
    for i, adr in enumerate(food_q):
        d.qpos[adr : adr + 3] = p0 + FOOD_GRID[i]
        d.qpos[adr + 3 : adr + 7] = [1, 0, 0, 0]
    # Upstream settles for 25 steps of 0.02 s. A 0.02 s step lets the top layer, falling 1 cm onto the
    # bottom layer, pass through it (discrete contacts, 5 mm spheres), so the same 0.5 s is simulated
    # here in steps of 0.002 s; resting food is stable at the env's 0.02 s.
    # The arm is held still meanwhile (upstream's motors hold it; here nothing else would).
    dt = m.opt.timestep
    m.opt.timestep = dt / SETTLE_REFINE
    q_arm = d.qpos[arm.qadr].copy()
    try:
        for _ in range(SETTLE_STEPS * SETTLE_REFINE):
            mujoco.mj_step(m, d)
            d.qpos[arm.qadr], d.qvel[arm.dofadr] = q_arm, 0.0
    finally:
        m.opt.timestep = dt
    pos = np.array([d.qpos[a : a + 3] for a in food_q])
    local = (pos - d.site_xpos[spoon]) @ d.site_xmat[spoon].reshape(3, 3)
    in_scoop = (np.abs(local[:, 0]) < 0.018) & (local[:, 1] > 0.0) & (local[:, 1] < 0.03) & (np.abs(local[:, 2]) < 0.03)
    if not in_scoop.all():
        return None
    return np.array([d.qpos[a : a + 7] for a in food_q])


def build_bank(robot: str, size: int, seed: int = 0, verbose: bool = True) -> dict[str, np.ndarray]:
    spec = robot_spec(robot)
    rng = np.random.default_rng(seed)
    models = {g: load_model(robot, g) for g in ("male", "female")}
    arms = {g: _Arm(models[g], spec) for g in models}
    out = {k: [] for k in ("female", "base_pos", "base_yaw", "arm_q", "food_qpos")}
    t0, tries = time.time(), 0
    while len(out["female"]) < size:
        tries += 1
        gender = ("male", "female")[len(out["female"]) % 2]
        m, arm = models[gender], arms[gender]
        d = arm.d
        d.qpos[:] = m.qpos0
        mujoco.mj_kinematics(m, d)
        mouth = d.site_xpos[m.site("mouth").id].copy()
        sol = None
        for _attempt in range(3):
            sol = _solve_entry(arm, rng, mouth)
            if sol is None:
                continue
            base_pos, yaw, q = sol
            arm.set_base(base_pos, yaw)
            d.qpos[arm.qadr] = q
            if not _overlaps_scene(m, d, *_geom_groups(m)):
                break
            sol = None
        if sol is None:
            continue
        food = _settle_food(m, d, arm)
        if food is None:
            continue
        out["female"].append(gender == "female")
        out["base_pos"].append(base_pos)
        out["base_yaw"].append(yaw)
        out["arm_q"].append(q)
        out["food_qpos"].append(food)
        if verbose and len(out["female"]) % 16 == 0:
            print(f"{robot}: {len(out['female'])}/{size} entries ({tries} tries, {time.time() - t0:.0f} s)", flush=True)
    return {k: np.asarray(v) for k, v in out.items()}


def load_bank(robot: str) -> dict[str, np.ndarray]:
    path = bank_path(robot)
    if not path.exists():
        raise FileNotFoundError(f"initial-state bank {path} is missing; run python -m mjx_assist.envs.init_bank --robot {robot}")
    with np.load(path) as f:
        return {k: f[k] for k in f.files}


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--robot", default="all", choices=["all", *ROBOTS])
    p.add_argument("--size", type=int, default=128)
    p.add_argument("--seed", type=int, default=0)
    args = p.parse_args(argv)
    for robot in ROBOTS if args.robot == "all" else [args.robot]:
        bank = build_bank(robot, args.size, args.seed)
        np.savez_compressed(bank_path(robot), **bank)
        print(f"wrote {bank_path(robot)}")


if __name__ == "__main__":
    main()

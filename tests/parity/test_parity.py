"""Parity of the MJX port with its PyBullet twin (issue: PyBullet parity suite), for every robot.

The twin (mjx_assist/parity/twin.py) is the env's own MJCF written out as URDF and loaded into PyBullet;
the reference reward (mjx_assist/parity/reward_ref.py) computes spec section 7 from PyBullet queries only.
Each test builds MJX states, copies them into the twin and compares term by term. Numbers measured on
these cases are in docs/fidelity.md ("Parity with PyBullet").
"""

from __future__ import annotations

import mujoco
import numpy as np
import parity_cases as cases
import pybullet as pb
import pytest
from conftest import BATCH

from mjx_assist.parity.reward_ref import HIGH_FORCE, ReferenceReward
from mjx_assist.parity.sync import load_into_twin, unbatch
from mjx_assist.parity.twin import anchored_target

# Unsaturated servo (spec 1.1): each env step removes 1 - 0.975^5 of the error between angle and target.
SERVO_FRACTION = 1 - (1 - 0.025) ** 5


def _twin(c):
    return cases.twins_for(c.env.robot)


def test_twin_inertia_matches_model(robot_env):
    """The URDF carries the model's masses and inertias: PyBullet's joint-space inertia of arm and head equals
    MuJoCo's on the same state."""
    c = robot_env
    state = cases.start(c, seed=0)
    for b in range(BATCH):
        u = unbatch(state, b)
        twin = load_into_twin(_twin(c), u)
        m, d = cases.mujoco_view(twin, u)
        mujoco.mj_forward(m, d)
        full = np.zeros((m.nv, m.nv))
        mujoco.mj_fullM(m, d, full)
        for body, joints, dof in ((twin.robot, twin.r_joints, twin.r_dof), (twin.human, twin.h_joints, twin.h_dof)):
            q = [s[0] for s in pb.getJointStates(body, joints.tolist(), physicsClientId=twin.client)]
            m_pb = np.array(pb.calculateMassMatrix(body, q, physicsClientId=twin.client))
            # float64 on both sides; 1e-6 relative leaves room for the URDF's text round trip only
            np.testing.assert_allclose(m_pb, full[np.ix_(dof, dof)], rtol=1e-6, atol=1e-9)


def test_kinematics_spoon_ee_mouth(robot_env):
    """20 random arm and head configurations (random base poses, both genders): world poses of the spoon,
    the end effector and the mouth target agree."""
    c, env = robot_env, robot_env.env
    rng = np.random.default_rng(0)
    base = cases.start(c, seed=1)
    worst_pos = worst_rot = 0.0
    for _ in range(20 // BATCH):
        out = c.step(cases.random_configs(c, base, rng), c.zeros())  # the step ends with MJX's kinematics
        for b in range(BATCH):
            u = unbatch(out, b)
            twin = load_into_twin(_twin(c), u)
            for site in ("spoon", "ee", "mouth"):
                pos, quat = twin.link_pose(*twin.site_link(site))
                sid = getattr(env, f"site_{site}")
                rot = np.array(pb.getMatrixFromQuaternion(quat)).reshape(3, 3)
                worst_pos = max(worst_pos, float(np.abs(pos - u.data.site_xpos[sid]).max()))
                worst_rot = max(worst_rot, cases.rot_angle(rot, u.data.site_xmat[sid]))
    # The issue asks for 1 mm and 0.01 rad; float32 MJX against float64 PyBullet measures < 1e-6, so
    # 1e-5 m and 1e-5 rad catch any modelling error (a wrong joint origin or axis is >= 1e-4).
    assert worst_pos < 1e-5, worst_pos
    assert worst_rot < 1e-5, worst_rot


def test_distance_action_ee_speed_on_identical_states(robot_env):
    """Distance, action and end-effector speed terms of the MJX step against the reference computed on the
    same state in the twin (joint velocities set in both engines: random arm and head rates before the step,
    the step's resulting rates copied over; raw actions beyond [-1, 1])."""
    c, env = robot_env, robot_env.env
    rng = np.random.default_rng(2)
    state = cases.start(c, seed=3)
    qvel = np.array(state.data.qvel)
    qvel[:, env.r_dof] = rng.uniform(-1.0, 1.0, (BATCH, 7))
    qvel[:, env.h_dof] = rng.uniform(-1.0, 1.0, (BATCH, 4))
    action = {"robot": rng.normal(0, 1.5, (BATCH, 7)), "human": rng.normal(0, 1.5, (BATCH, 4))}
    out = c.step(cases.with_data(state, qvel=qvel), cases.batched(action))
    for b in range(BATCH):
        u = unbatch(out, b)
        ref = ReferenceReward(load_into_twin(_twin(c), u)).after_step([action["robot"][b], action["human"][b]])
        # float32 positions of ~1 m: a few 1e-7 m; anything systematic (wrong site, frame) is >= 1e-4
        assert abs(ref["distance"] - float(u.metrics["distance"])) < 1e-5
        # the float32 action norm against a float64 one
        assert ref["action"] == pytest.approx(float(u.metrics["action"]), rel=1e-6)
        assert u.metrics["ee_velocity"] < -1e-3, "the constructed state should move the end effector"
        # float32 Jacobian times velocity (rates ~1 rad/s): 1e-6 m/s; a centre-of-mass or angular mix-up is >= 1e-3
        assert abs(ref["ee_velocity"] - float(u.metrics["ee_velocity"])) < 1e-5


def test_food_eaten_spilled_hit_counts(robot_env):
    """Particles placed by hand (see cases.food_event_layout): the same particles are eaten, spilled and
    counted as first touches in both engines, with the same food reward and nearly the same eaten speed."""
    c = robot_env
    state = cases.food_event_layout(c, cases.start(c, seed=4))
    out = c.step(state, c.zeros())
    for b in range(BATCH):
        u = unbatch(out, b)
        ref = cases.twin_rollout(_twin(c), state, b, [c.zeros()])[0]
        assert (ref["eaten"], ref["spilled"], ref["hit"]) == (2, 4, 2)
        for key in ("eaten", "spilled", "hit", "food", "food_hit"):
            assert ref[key] == float(u.metrics[key]), key
        np.testing.assert_array_equal(np.asarray(u.info["food_status"]), [1, 1, 2, 0, 2, 2, 2, 0])
        # speed of the eaten particles, 2 g dt each: PyBullet's multibody integration of the weight force
        # ends 0.3 % faster (measured on a free particle); a missing or doubled particle is 50 % off
        assert ref["food_velocity"] == pytest.approx(float(u.metrics["food_velocity"]), rel=1e-2)
        assert float(u.metrics["food_velocity"]) == pytest.approx(-2 * 2 * cases.GRAVITY * c.env.dt, rel=1e-4)


def test_spoon_pressed_on_face_forces(robot_env):
    """The spoon touching the face and the arm pushing toward the head's centre for five steps (head held):
    both engines read spoon-on-person forces below the 10 N switch at every step, and their totals agree
    within a factor of two. The force and high-force terms follow each engine's force."""
    c = robot_env
    state, push = cases.press_on_face(c, cases.start(c, seed=13), speed=0.0)
    action = {"robot": push, "human": np.zeros((BATCH, 4), np.float32)}
    steps, mjx_states = 5, []
    s = state
    for _ in range(steps):
        s = c.step(s, cases.batched(action))
        mjx_states.append(s)
    for b in range(BATCH):
        ref = cases.twin_rollout(_twin(c), state, b, [action] * steps)
        f_mjx = np.array([float(unbatch(s, b).obs["human"][22]) for s in mjx_states])
        f_pb = np.array([r["force_spoon"] for r in ref])
        # same side of the 10 N switch at every step: a quasi-static push of 1 N m motors stays well below
        assert (f_mjx < HIGH_FORCE).all() and (f_pb < HIGH_FORCE).all(), (f_mjx, f_pb)
        assert f_mjx.sum() > 1.0 and f_pb.sum() > 1.0, "the spoon should press on the face"
        # soft (MuJoCo) against rigid (PyBullet) contacts: single steps differ by up to 3x (one engine may
        # read a bounce as zero); five-step totals are 0.78-1.05x apart on this seed, 0.63-2.5x over seeds
        # 10-15 (PR2 reads more in PyBullet). 2x still fails a force read from the wrong contacts (0 or many x)
        assert 0.5 < f_pb.sum() / f_mjx.sum() < 2.0, (f_mjx, f_pb)
        for s, r, f in zip(mjx_states, ref, f_mjx):
            u = unbatch(s, b)
            total = float(u.info["total_force_on_human"])
            assert float(u.metrics["force"]) == pytest.approx(-0.01 * total, rel=1e-5, abs=1e-7)
            assert float(u.metrics["high_force"]) == 0.0 and r["high_force"] == 0.0
            assert r["force"] == pytest.approx(-0.01 * (r["force_robot"] + r["force_spoon"]))


def test_high_force_switch_on_impact(robot_env):
    """The arm swung into the face at 2 m/s: each engine's high-force term is -0.05 F exactly when its spoon
    force is 10 N or more. Impact forces depend on each engine's contact model and substep timing (rigid
    against soft, up to 5x apart, see docs/fidelity.md), so only the switch is compared here."""
    c = robot_env
    # seed 11: each engine reads 10 N or more on some step of the batch (the impacts are erratic: on Jaco's
    # seeds 10-15 a given env's peak is anywhere from 0 to 47 N, and the engines' peaks 0.2-5x apart)
    state, push = cases.press_on_face(c, cases.start(c, seed=11), speed=2.0)
    action = {"robot": push, "human": np.zeros((BATCH, 4), np.float32)}
    s = state
    mjx_states = []
    for _ in range(3):
        s = c.step(s, cases.batched(action))
        mjx_states.append(s)
    peaks = {"mjx": [], "pybullet": []}
    for b in range(BATCH):
        ref = cases.twin_rollout(_twin(c), state, b, [action] * 3)
        peaks["mjx"].append(max(float(unbatch(s, b).obs["human"][22]) for s in mjx_states))
        peaks["pybullet"].append(max(r["force_spoon"] for r in ref))
        for s, r in zip(mjx_states, ref):
            f = float(unbatch(s, b).obs["human"][22])
            expect = -0.05 * f if f >= HIGH_FORCE else 0.0
            assert float(unbatch(s, b).metrics["high_force"]) == pytest.approx(expect, rel=1e-5)
            f = r["force_spoon"]
            assert r["high_force"] == pytest.approx(-0.05 * f if f >= HIGH_FORCE else 0.0)
    # the switch's high side is reached in both engines, and not by every env in both (its low side)
    assert max(peaks["mjx"]) >= HIGH_FORCE and max(peaks["pybullet"]) >= HIGH_FORCE, peaks
    assert min(peaks["mjx"] + peaks["pybullet"]) < HIGH_FORCE, peaks


def test_rollout_tracks_twin_and_control_law(robot_env):
    """20 env steps from the same state with the same random actions in both engines: distance and
    end-effector speed track, joint angles agree, and the light joints (wrist roll, head x and z) follow the
    unsaturated control law of spec 1.1 in both."""
    c, env = robot_env, robot_env.env
    steps = 20
    state = cases.start(c, seed=1)
    rng = np.random.default_rng(5)
    actions = [{"robot": rng.uniform(-1, 1, (BATCH, 7)), "human": rng.uniform(-1, 1, (BATCH, 4))} for _ in range(steps)]
    s, mjx_states = state, []
    for a in actions:
        s = c.step(s, cases.batched(a))
        mjx_states.append(s)
    for b in range(BATCH):
        ref = cases.twin_rollout(_twin(c), state, b, actions)
        u0 = unbatch(state, b)
        q_mjx = [(u0.data.qpos[env.r_qadr], u0.data.qpos[env.h_qadr])]
        q_pb = [(u0.data.qpos[env.r_qadr], u0.data.qpos[env.h_qadr])]
        for t, (s, r) in enumerate(zip(mjx_states, ref)):
            u = unbatch(s, b)
            # the joint differences below move the spoon by a few mm (measured <= 4 mm)
            assert abs(r["distance"] - float(u.metrics["distance"])) < 6e-3, t
            # speeds of 0.01-0.06 m/s; measured <= 0.01 m/s apart (saturated heavy joints, food contacts)
            assert abs(r["ee_velocity"] - float(u.metrics["ee_velocity"])) / 0.25 < 0.015, t
            # heavy joints saturate at 1 N m and are solved by different iterative solvers: measured <= 0.013 rad
            # after 20 steps (the port's old 16-sweep servo drifted 0.05 rad, its lagged contact load 0.02 rad)
            np.testing.assert_allclose(r["q_robot"], u.data.qpos[env.r_qadr], atol=0.02, err_msg=f"step {t}")
            np.testing.assert_allclose(r["q_human"], u.data.qpos[env.h_qadr], atol=2e-3, err_msg=f"step {t}")
            q_mjx.append((u.data.qpos[env.r_qadr], u.data.qpos[env.h_qadr]))
            q_pb.append((r["q_robot"], r["q_human"]))
        lo_h, hi_h = u0.info["human_lo"], u0.info["human_hi"]
        for name, traj in (("mjx", q_mjx), ("pybullet", q_pb)):
            for t, a in enumerate(actions):
                (qr, qh), (qr1, qh1) = traj[t], traj[t + 1]
                law_r = SERVO_FRACTION * (anchored_target(qr, a["robot"][b], env.r_lo, env.r_hi) - qr)
                law_h = SERVO_FRACTION * (anchored_target(qh, a["human"][b], lo_h, hi_h) - qh)
                # head x and z: measured <= 1e-4 rad off the law (light, never saturated)
                np.testing.assert_allclose((qh1 - qh)[[1, 3]], law_h[[1, 3]], atol=5e-4, err_msg=f"{name} {t}")
                # wrist roll carries the food: the load moves it by up to 3 mrad per step in PyBullet
                # (1 mrad in MJX); the port's old lagged contact load added 1 mrad on top of this
                assert abs((qr1 - qr)[6] - law_r[6]) < 4e-3, (name, t)


def test_bench_pybullet_mode(capsys, tmp_path):
    """`bench --engine pybullet` runs the twin for --pybullet-steps steps and writes its table row and JSON
    line (its speed is the benchmark's to report, not a test's)."""
    import json

    from mjx_assist.studies import bench

    out = tmp_path / "bench.jsonl"
    bench.main(["--robot", "sawyer", "--engine", "pybullet", "--pybullet-steps", "30", "--out", str(out)])
    assert "| sawyer | pybullet | twin |" in capsys.readouterr().out
    line = json.loads(out.read_text())
    assert (line["robot"], line["engine"], line["steps"]) == ("sawyer", "pybullet", 30)

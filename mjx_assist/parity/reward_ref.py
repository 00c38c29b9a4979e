"""The reward of spec section 7, computed from PyBullet queries on the twin only.

Written from the spec, not from `mjx_assist.envs.reward` or the env: poses and velocities come from
`getLinkState` / `getBaseVelocity`, forces from `getContactPoints`, the spill test from `getClosestPoints`.
Call `ReferenceReward.after_step(action)` once after each `Twin.step`; it keeps the food bookkeeping of one
episode (eaten, spilled, already charged for touching the person) like upstream's env does.
"""

from __future__ import annotations

import numpy as np
import pybullet as pb

from mjx_assist.parity.twin import Twin

# Spec 7, weights of the [feeding] and [human_preferences] config sections.
WEIGHTS = {
    "distance": 1.0,
    "action": 0.01,
    "food": 1.0,
    "ee_velocity": 0.25,
    "force": 0.01,
    "high_force": 0.05,
    "food_hit": 1.0,
    "food_velocity": 1.0,
}
EATEN_RADIUS = 0.03  # m, particle centre to mouth target (spec 5)
SPILL_DISTANCE = 0.1  # m, no point of the spoon within this distance of the particle (spec 5)
HIGH_FORCE = 10.0  # N, spoon on the person (spec 7)
FOOD_EATEN, FOOD_SPILLED = 20.0, -5.0
# The spoon as the person feels it: scoop and handle. The port's thick support plates under the scoop
# (docs/fidelity.md) are not part of the real spoon, whose scoop is 1.7 cm deep.
SPOON_GEOMS = ("spoon_scoop", "spoon_handle")


class ReferenceReward:
    """Reward terms (weighted, keyed as the env's `metrics`) plus counts and forces, for one twin episode."""

    def __init__(self, twin: Twin, seed: int = 0):
        self.twin = twin
        self.rng = np.random.default_rng(seed)
        self.reset()

    def reset(self, in_play=None, hit=None):
        """Start the bookkeeping (optionally from an MJX state's food status and hit flags)."""
        n = len(self.twin.food)
        self.in_play = np.ones(n, bool) if in_play is None else np.asarray(in_play, bool).copy()
        self.eaten_before = np.zeros(n, bool)
        self.flagged = np.zeros(n, bool) if hit is None else np.asarray(hit, bool).copy()

    def forces(self) -> tuple[float, float]:
        """(robot on person, spoon on person): normal forces of the last substep's contact points."""
        tw, c = self.twin, self.twin.client
        spoon_links = {tw.geom_link(g)[1] for g in SPOON_GEOMS}
        robot = spoon = 0.0
        for point in pb.getContactPoints(bodyA=tw.robot, bodyB=tw.human, physicsClientId=c):
            if point[3] in spoon_links:
                spoon += point[9]
            else:
                robot += point[9]
        return robot, spoon

    def after_step(self, action) -> dict:
        tw, c = self.twin, self.twin.client
        spoon_pos, _ = tw.link_pose(*tw.site_link("spoon"))
        mouth, _ = tw.link_pose(*tw.site_link("mouth"))
        ee_speed = float(np.linalg.norm(tw.link_velocity(*tw.site_link("ee"))))
        f_robot, f_spoon = self.forces()

        # Food: in play -> eaten within 3 cm of the mouth, else spilled when the spoon is 10 cm away or more.
        eaten, spilled, speeds = [], [], []
        touching = [len(pb.getContactPoints(bodyA=f, bodyB=tw.human, physicsClientId=c)) > 0 for f in tw.food]
        for i, body in enumerate(tw.food):
            if not self.in_play[i]:
                continue
            pos, _ = pb.getBasePositionAndOrientation(body, physicsClientId=c)
            if np.linalg.norm(np.array(pos) - mouth) < EATEN_RADIUS:
                eaten.append(i)
                speeds.append(float(np.linalg.norm(pb.getBaseVelocity(body, physicsClientId=c)[0])))
            elif not self._spoon_within(body, SPILL_DISTANCE):
                spilled.append(i)
        # First touches of the person in the last substep, by particles never eaten before this step.
        hits = [i for i in range(len(tw.food)) if touching[i] and not self.flagged[i] and not self.eaten_before[i]]
        for i in eaten:  # out of play: far away and at rest (upstream teleports them)
            far = self.rng.uniform(1000.0, 2000.0, size=3)
            pb.resetBasePositionAndOrientation(tw.food[i], far, (0, 0, 0, 1), physicsClientId=c)
            pb.resetBaseVelocity(tw.food[i], (0, 0, 0), (0, 0, 0), physicsClientId=c)
        self.in_play[eaten + spilled] = False
        self.eaten_before[eaten] = True
        self.flagged[hits] = True

        raw = {
            "distance": -float(np.linalg.norm(mouth - spoon_pos)),
            "action": -float(np.linalg.norm(np.concatenate([np.ravel(a) for a in action]))),
            "food": FOOD_EATEN * len(eaten) + FOOD_SPILLED * len(spilled),
            "ee_velocity": -ee_speed,
            "force": -(f_robot + f_spoon),
            "high_force": -f_spoon if f_spoon >= HIGH_FORCE else 0.0,
            "food_hit": -float(len(hits)),
            "food_velocity": -float(sum(speeds)),
        }
        out = {k: WEIGHTS[k] * v for k, v in raw.items()}
        out["reward"] = sum(out.values())
        out.update(eaten=len(eaten), spilled=len(spilled), hit=len(hits), force_robot=f_robot, force_spoon=f_spoon)
        return out

    def _spoon_within(self, food_body: int, distance: float) -> bool:
        tw, c = self.twin, self.twin.client
        for geom in SPOON_GEOMS:
            body, link = tw.geom_link(geom)
            if pb.getClosestPoints(food_body, body, distance, linkIndexB=link, physicsClientId=c):
                return True
        return False

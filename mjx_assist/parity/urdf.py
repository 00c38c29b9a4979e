"""URDF text from a compiled feeding scene, so that PyBullet loads the very model the MJX env simulates.

One URDF per subtree of the MuJoCo body tree (robot, person, each food particle). Every MuJoCo body becomes a
link with its mass and inertia (diagonal, in its inertial frame); a body with several hinges becomes a chain of
links, one per hinge, the last one carrying the body. Each colliding geom gets its own link on a fixed joint,
so PyBullet's per-link collision filter can reproduce MuJoCo's per-geom one exactly, and each site gets a
massless link, so PyBullet reports its pose and velocity like any link's.
"""

from __future__ import annotations

import dataclasses
import math
from xml.sax.saxutils import quoteattr

import mujoco
import numpy as np

# Without an <inertial> PyBullet gives a link 1 kg; frames, sites and geom links weigh nothing.
MASSLESS = '<inertial><mass value="0"/><inertia ixx="0" iyy="0" izz="0" ixy="0" ixz="0" iyz="0"/></inertial>'
# MuJoCo writes a continuous joint's "range" as a huge one (PR2's rolls use +-1e10).
UNLIMITED = 1e9


def quat_to_mat(q) -> np.ndarray:
    """MuJoCo quaternion (w, x, y, z) to a rotation matrix."""
    m = np.zeros(9)
    mujoco.mju_quat2Mat(m, np.asarray(q, dtype=float))
    return m.reshape(3, 3)


def mat_to_rpy(r: np.ndarray) -> tuple[float, float, float]:
    """Fixed-axis roll-pitch-yaw (R = Rz Ry Rx, URDF's convention), also at pitch = +-pi/2."""
    pitch = math.asin(-max(-1.0, min(1.0, r[2, 0])))
    if abs(r[2, 0]) < 1 - 1e-12:
        roll, yaw = math.atan2(r[2, 1], r[2, 2]), math.atan2(r[1, 0], r[0, 0])
    else:  # gimbal lock: only roll - yaw (or roll + yaw) is defined; put it all in yaw
        roll, yaw = 0.0, math.atan2(-r[0, 1], r[1, 1])
    return roll, pitch, yaw


def _origin(pos, quat) -> str:
    rpy = mat_to_rpy(quat_to_mat(quat))
    return f'<origin xyz="{_v(pos)}" rpy="{_v(rpy)}"/>'


def _f(x) -> str:
    return repr(float(x))  # shortest text that reads back to the same double


def _v(x) -> str:
    return " ".join(_f(a) for a in x)


@dataclasses.dataclass
class Subtree:
    """A URDF and what its link names mean: MuJoCo body, geom and site ids, and hinge joint names."""

    name: str
    urdf: str
    body_links: dict[int, str]
    geom_links: dict[int, str]
    site_links: dict[int, str]
    joints: dict[str, tuple[float, float]]  # hinge name -> MuJoCo range


def _geometry(m: mujoco.MjModel, g: int) -> str:
    size, kind = m.geom_size[g], m.geom_type[g]
    if kind == mujoco.mjtGeom.mjGEOM_SPHERE:
        return f'<sphere radius="{_f(size[0])}"/>'
    if kind == mujoco.mjtGeom.mjGEOM_CAPSULE:  # URDF length is the cylinder part, as MuJoCo's 2 * half-length
        return f'<capsule radius="{_f(size[0])}" length="{_f(2 * size[1])}"/>'
    if kind == mujoco.mjtGeom.mjGEOM_CYLINDER:
        return f'<cylinder radius="{_f(size[0])}" length="{_f(2 * size[1])}"/>'
    if kind == mujoco.mjtGeom.mjGEOM_BOX:
        return f'<box size="{_v(2 * size)}"/>'
    raise ValueError(f"geom {m.geom(g).name!r}: type {kind} has no URDF primitive")


def subtree_urdf(m: mujoco.MjModel, root: str, colliding: set[int]) -> Subtree:
    """The URDF of the MuJoCo subtree under body `root` (its frame is the URDF base link's frame).

    `colliding` names the geoms that get collision links; other geoms only matter through the body's mass
    and inertia, which MuJoCo has already folded into each body."""
    root_id = m.body(root).id
    links, joints = [], []
    out = Subtree(root, "", {}, {}, {}, {})

    def link(name, inertial=MASSLESS):
        links.append(f'  <link name="{name}">{inertial}</link>')

    def fixed(parent, child, origin):
        joints.append(
            f'  <joint name="{child}_joint" type="fixed"><parent link="{parent}"/><child link="{child}"/>'
            f"{origin}</joint>"
        )

    def add_body(b: int, parent_link: str | None):
        name = m.body(b).name or f"body_{b}"
        joints_of_body = range(m.body_jntadr[b], m.body_jntadr[b] + m.body_jntnum[b])
        hinges = [j for j in joints_of_body if m.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE]
        if b != root_id and m.body_jntnum[b] != len(hinges):
            raise ValueError(f"body {name!r}: only hinge joints below the subtree root are supported")
        origin = _origin(m.body_pos[b], m.body_quat[b])
        prev = parent_link
        for k, j in enumerate(hinges):
            if np.any(m.jnt_pos[j] != 0):
                raise ValueError(f"joint {m.joint(j).name!r}: joint anchors off the body origin are not supported")
            jname = m.joint(j).name
            child = name if k == len(hinges) - 1 else f"{name}__{jname}"
            if child != name:
                link(child)  # massless frame between two hinges of one body
            lo, hi = m.jnt_range[j]
            out.joints[jname] = (float(lo), float(hi))
            # The person's joints (human_*) are clamped by the twin with per-episode limits, as upstream's
            # programmatic body; robot joints keep their URDF limits, which PyBullet enforces.
            limited = bool(m.jnt_limited[j]) and max(abs(lo), abs(hi)) < UNLIMITED and not jname.startswith("human_")
            kind = "revolute" if limited else "continuous"
            limit = f'<limit lower="{_f(lo)}" upper="{_f(hi)}" effort="1" velocity="1000"/>' if limited else ""
            joints.append(
                f'  <joint name="{jname}" type="{kind}"><parent link="{prev}"/><child link="{child}"/>'
                f'{origin if k == 0 else ""}<axis xyz="{_v(m.jnt_axis[j])}"/>{limit}</joint>'
            )
            prev = child
        mass = float(m.body_mass[b])
        inertial = MASSLESS
        if mass > 0:
            ixx, iyy, izz = m.body_inertia[b]
            inertial = (
                f"<inertial>{_origin(m.body_ipos[b], m.body_iquat[b])}<mass value=\"{_f(mass)}\"/>"
                f'<inertia ixx="{_f(ixx)}" iyy="{_f(iyy)}" izz="{_f(izz)}" ixy="0" ixz="0" iyz="0"/></inertial>'
            )
        link(name, inertial)
        out.body_links[b] = name
        if prev is not None and not hinges:
            fixed(prev, name, origin)
        for g in range(m.body_geomadr[b], m.body_geomadr[b] + m.body_geomnum[b]):
            if g not in colliding:
                continue
            gname = f"geom_{m.geom(g).name or g}"
            geometry = _geometry(m, g)
            links.append(f'  <link name="{gname}">{MASSLESS}<collision><geometry>{geometry}</geometry></collision></link>')
            fixed(name, gname, _origin(m.geom_pos[g], m.geom_quat[g]))
            out.geom_links[g] = gname
        for s in np.flatnonzero(m.site_bodyid == b):
            sname = f"site_{m.site(s).name}"
            link(sname)
            fixed(name, sname, _origin(m.site_pos[s], m.site_quat[s]))
            out.site_links[int(s)] = sname
        for c in np.flatnonzero((m.body_parentid == b) & (np.arange(m.nbody) != b)):
            add_body(int(c), name)

    add_body(root_id, None)
    out.urdf = f"<robot name={quoteattr(root)}>\n" + "\n".join(links + joints) + "\n</robot>\n"
    return out

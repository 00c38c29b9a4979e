"""Loading the feeding scenes: one MJCF per robot, with the male or the female person swapped in."""

from __future__ import annotations

import pathlib

import mujoco

from mjx_assist.envs.robots import robot_spec

ASSETS = pathlib.Path(__file__).resolve().parents[2] / "assets"
GENDERS = ("male", "female")


def scene_path(robot: str) -> pathlib.Path:
    robot_spec(robot)
    return ASSETS / f"feeding_{robot}.xml"


def load_model(robot: str, gender: str = "male") -> mujoco.MjModel:
    """The compiled scene for `robot` with a `gender` person. Both genders share one structure
    (same bodies, joints, geoms and contact pairs), so their arrays can be mixed per environment."""
    if gender not in GENDERS:
        raise ValueError(f"unknown gender {gender!r}; valid: {', '.join(GENDERS)}")
    path = scene_path(robot)
    if gender == "male":
        return mujoco.MjModel.from_xml_path(str(path))
    # The scene includes human_male.xml; compile the same text with the female file in its place.
    xml = path.read_text().replace('file="human_male.xml"', 'file="human_female.xml"')
    assets = {
        str(p.relative_to(ASSETS)): p.read_bytes() for p in ASSETS.rglob("*.xml") if p != path
    }
    return mujoco.MjModel.from_xml_string(xml, assets)

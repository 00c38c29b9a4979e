"""Small frame and distance helpers on jax arrays (MuJoCo quaternions are w, x, y, z)."""

from __future__ import annotations

import jax.numpy as jnp


def quat_mul(a, b):
    aw, ax, ay, az = a[..., 0], a[..., 1], a[..., 2], a[..., 3]
    bw, bx, by, bz = b[..., 0], b[..., 1], b[..., 2], b[..., 3]
    return jnp.stack(
        [
            aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
        ],
        axis=-1,
    )


def quat_conj(q):
    return q * jnp.array([1.0, -1.0, -1.0, -1.0])


def quat_to_mat(q):
    w, x, y, z = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    return jnp.stack(
        [
            jnp.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
            jnp.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
            jnp.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1),
        ],
        -2,
    )


def wxyz_to_xyzw(q):
    """PyBullet's (and the spec's) quaternion order, with no sign canonicalisation."""
    return jnp.concatenate([q[..., 1:], q[..., :1]], axis=-1)


def yaw_quat(yaw):
    return jnp.stack([jnp.cos(yaw / 2), 0.0 * yaw, 0.0 * yaw, jnp.sin(yaw / 2)], axis=-1)


def in_frame(frame_pos, frame_quat, pos, quat=None):
    """Express a world position (and orientation) in the frame (frame_pos, frame_quat)."""
    rot = quat_to_mat(frame_quat)
    local_pos = (pos - frame_pos) @ rot
    if quat is None:
        return local_pos
    return local_pos, quat_mul(quat_conj(frame_quat), quat)


def point_segment_distance(p, a, b):
    """Distance from points p [..., 3] to the segment a-b."""
    ab = b - a
    t = jnp.clip(jnp.sum((p - a) * ab, -1) / jnp.maximum(jnp.sum(ab * ab, -1), 1e-12), 0.0, 1.0)
    return jnp.linalg.norm(p - (a + t[..., None] * ab), axis=-1)


def point_box_distance(p, center, rot, half):
    """Distance from points p [..., 3] to a box (0 inside)."""
    local = (p - center) @ rot
    return jnp.linalg.norm(jnp.maximum(jnp.abs(local) - half, 0.0), axis=-1)

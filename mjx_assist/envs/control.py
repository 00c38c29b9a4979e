"""Upstream's joint control law (spec 1.1 and 1.2) as a first-order servo under a 1 N m torque cap.

PyBullet's position motor is a velocity constraint: each substep it asks for v* = (kp / dt) (target - q)
and may spend at most force * dt of impulse, and its solver finds the impulses of all motors of an arm
together. The same happens here: the torques tau in [-1, 1]^n for which every joint that is not at the cap
reaches v* in one substep, v + dt M^-1 (tau - c) = v*, solve a small box-constrained problem (M the arm's
joint-space inertia, c its bias forces), found by projected Gauss-Seidel and applied by motors.
Unsaturated, each substep removes kp = 2.5 % of the error, so an env step moves 0.25 a (1 - 0.975^5)
= 0.0297 a rad; heavy joints saturate and move slower, as upstream.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp

ACTION_SCALE = 0.05  # rad per substep per unit action
SUBSTEPS = 5
POSITION_GAIN = 0.025  # PyBullet kp: fraction of the error asked for per substep
MAX_TORQUE = 1.0  # N m, robot and human


def anchored_target(q, action, lo, hi):
    """Target re-anchored to the measured angles: clamp(q + 0.25 clip(a)), limits on both sides."""
    return jnp.clip(q + SUBSTEPS * ACTION_SCALE * jnp.clip(action, -1.0, 1.0), lo, hi)


def tremor_target(internal, action, lo, hi):
    """The tremor person's internal target: five steps of 0.05 a, each dropped if it would leave the limits.
    Not re-anchored to the measured angles and not clamped (spec 1.2)."""
    delta = ACTION_SCALE * jnp.clip(action, -1.0, 1.0)
    for _ in range(SUBSTEPS):
        nxt = internal + delta
        internal = jnp.where((nxt < lo) | (nxt > hi), internal, nxt)
    return internal


# Sweeps of projected Gauss-Seidel: the heavy, coupled proximal joints converge slowly. 16 left velocity
# errors of 0.04 rad/s when several joints saturate (the arm drifted 0.05 rad from the PyBullet twin in 20
# steps); 64 leave 2e-5 rad/s, as PyBullet's own solve.
PGS_SWEEPS = 64


def spd_inverse(m):
    """The inverse of a small symmetric positive definite matrix [n, n], by a Cholesky factorisation unrolled
    into plain arithmetic. jnp.linalg.inv calls LAPACK's batched LU on CPU, which splits a large batch over
    the same thread pool that runs it: two servo solves at once (robot and person) then wait for each other's
    workers, and a 2-core CPU hung at 3 480 envs (docs/robustness.md). Plain arithmetic also fuses on a GPU."""
    n = m.shape[-1]
    low = [[None] * n for _ in range(n)]  # the Cholesky factor L, M = L L^T
    for j in range(n):
        low[j][j] = jnp.sqrt(m[j, j] - sum(low[j][k] ** 2 for k in range(j)))
        for i in range(j + 1, n):
            low[i][j] = (m[i, j] - sum(low[i][k] * low[j][k] for k in range(j))) / low[j][j]
    inv = [[jnp.zeros_like(m[0, 0])] * n for _ in range(n)]  # L^-1, lower triangular
    for i in range(n):
        inv[i][i] = 1.0 / low[i][i]
        for j in range(i):
            inv[i][j] = -sum(low[i][k] * inv[k][j] for k in range(j, i)) / low[i][i]
    li = jnp.stack([jnp.stack(row) for row in inv])
    return li.T @ li  # M^-1 = L^-T L^-1


def servo_torque(target, q, v, mass, bias, dt):
    """Torques that drive v to v* = (kp / dt) (target - q) within one substep, each capped at MAX_TORQUE.

    Unsaturated this is M (v* - v) / dt + c exactly. Clipping that vector instead would let a joint whose
    neighbours hit the cap accelerate far past v* (their holding torques go missing)."""
    v_star = POSITION_GAIN / dt * (target - q)
    a = dt * spd_inverse(mass)  # velocity change per unit torque
    v_free = v - a @ bias
    n = q.shape[0]

    def sweep(_, tau):
        for i in range(n):
            residual = v_star[i] - (v_free[i] + a[i] @ tau)
            tau = tau.at[i].set(jnp.clip(tau[i] + residual / a[i, i], -MAX_TORQUE, MAX_TORQUE))
        return tau

    warm = jnp.clip(mass @ (v_star - v) / dt + bias, -MAX_TORQUE, MAX_TORQUE)
    return jax.lax.fori_loop(0, PGS_SWEEPS, sweep, warm)

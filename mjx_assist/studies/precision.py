"""Does the GPU's fast float32 matmul change the env's physics, and what does true float32 cost?

    python -m mjx_assist.studies.precision --robot jaco --batch 4096 --steps 50 --out docs/bench/precision.jsonl

JAX lets a float32 dot product run at reduced precision unless told otherwise (`jax_default_matmul_precision`:
on recent NVIDIA GPUs the default may use TF32, a 10-bit mantissa; "highest" is true float32; on CPU every
setting computes in float32). MJX's physics is full of dot products (mass matrix, Jacobians, the solver), and
the parity suite checks it on CPU only. Per precision in `--precisions`, the env batch steps from the same
resets under the same uniform random actions, compiled under that precision; each trajectory is compared
with the first precision's (the reference, "highest" by default): the largest |Δ qpos| over the batch after
1, 2, 5, 10, 20, 50, ... steps, the mean |Δ| of each env's summed reward, and env steps/s (best of
`--repeats` calls of the compiled scan, as `bench.py` times it). One JSON line per precision.
"""

from __future__ import annotations

import argparse
import contextlib
import time

import jax
import numpy as np

from mjx_assist.envs import ROBOTS, make_env
from mjx_assist.envs.wrappers import BatchedAutoReset
from mjx_assist.studies.jsonl import emit
from mjx_assist.studies.rollout import scripted_policy

PRECISIONS = ("highest", "default", "high", "float32", "tensorfloat32", "bfloat16")
CHECKPOINTS = (1, 2, 5, 10, 20, 50, 100, 200)


def compiled_trajectory(env, batch: int, steps: int, precision: str | None = None):
    """key -> (qpos [steps, batch, nq], reward [steps, batch]) of random-action steps from the env's resets,
    compiled with float32 dot products at `precision` (None: JAX's setting)."""
    wrapped, policy = BatchedAutoReset(env), scripted_policy("random")

    def run(key):
        key_reset, key_act = jax.random.split(key)
        state = wrapped.reset(jax.random.split(key_reset, batch))

        def body(state, key):
            state = wrapped.step(state, policy(state.obs, key))
            return state, (state.data.qpos, state.reward)

        return jax.lax.scan(body, state, jax.random.split(key_act, steps))[1]

    # the setting is read when the program is traced
    with jax.default_matmul_precision(precision) if precision else contextlib.nullcontext():
        return jax.jit(run).lower(jax.random.PRNGKey(0)).compile()


def divergence(qpos, reward, ref_qpos, ref_reward) -> dict:
    """How far a trajectory is from the reference: max |Δ qpos| over the batch at each checkpoint step (1-based,
    those within the trajectory and its last), and the mean over envs of |Δ summed reward|."""
    steps = qpos.shape[0]
    at = sorted({s for s in CHECKPOINTS if s <= steps} | {steps})
    gap = np.abs(np.asarray(qpos) - np.asarray(ref_qpos)).max(axis=(1, 2))
    ret = np.abs(np.asarray(reward).sum(0) - np.asarray(ref_reward).sum(0)).mean()
    return {"max_dqpos_at": {str(s): float(gap[s - 1]) for s in at}, "mean_dreturn": float(ret)}


def measure(env, batch: int, steps: int, repeats: int, precisions, seed: int = 0) -> list[dict]:
    key, rows, ref = jax.random.PRNGKey(seed), [], None
    for precision in precisions:
        t0 = time.perf_counter()
        fn = compiled_trajectory(env, batch, steps, precision)
        compile_s = time.perf_counter() - t0
        qpos, reward = jax.block_until_ready(fn(key))
        best = float("inf")
        for _ in range(repeats):
            t0 = time.perf_counter()
            jax.block_until_ready(fn(key))
            best = min(best, time.perf_counter() - t0)
        qpos, reward = np.asarray(qpos), np.asarray(reward)
        if ref is None:
            ref = (precision, qpos, reward)
        rows.append({"precision": precision, "reference": ref[0], "batch": batch, "steps": steps,
                     "compile_s": compile_s, "env_steps_per_s": batch * steps / best,
                     "mean_return": float(reward.sum(0).mean()), **divergence(qpos, reward, ref[1], ref[2])})
    return rows


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--robot", default="jaco", choices=ROBOTS)
    p.add_argument("--batch", type=int, default=4096)
    p.add_argument("--steps", type=int, default=50, help="env steps per trajectory (200 is one episode)")
    p.add_argument("--repeats", type=int, default=2)
    p.add_argument("--precisions", nargs="+", default=["highest", "default"], choices=PRECISIONS,
                   help="the first is the reference")
    p.add_argument("--out", help="append JSON lines here")
    args = p.parse_args(argv)
    if min(args.batch, args.steps, args.repeats) < 1:
        p.error("--batch, --steps and --repeats must be at least 1")
    env = make_env(args.robot)  # MJX-JAX: MuJoCo Warp's kernels do not take JAX's matmul precision
    device = jax.devices()[0].device_kind
    for row in measure(env, args.batch, args.steps, args.repeats, args.precisions):
        row.update(robot=args.robot, impl="jax", device=device, backend=jax.default_backend())
        emit(row, args.out)


if __name__ == "__main__":
    main()

"""Can XLA run two independent loops of one program side by side on a GPU? The probe behind dropping
td3.concurrent_updates (an epoch's updates on a second stream beside its rollout: slower, docs/benchmarks.md).

    python -m mjx_assist.studies.stream_probe --out stream_probe.jsonl

Two synthetic loops stand in for an off-policy epoch's parts: `updates`, a scan of gradient steps of a ReLU MLP
on a batch (a TD3 update's shape: small dense products, launch-bound), and `rollout`, a while loop whose trip
count the data decide (as MJX's solver's), so that the host reads its predicate back at every iteration. Each
variant is one jitted program, timed alone (median of `--calls` calls after a first one):

- `updates`, `rollout`: one loop alone;
- `sequential`: both, on one stream;
- `side`: the updates on GPU stream 1 (`side_stream` below) beside the rollout;
- `side_branch`: the same with a `lax.cond` in every update step (LTD3's information-step branch);
- `side_sizes`: the same with the updates reading an int32 vector through `jnp.maximum` (replay.sample_slots:
  the op XLA's check failed on when next18 compiled td3cc, docs/benchmarks.md).

A variant that XLA fails to compile gets its error instead of a time. Overlap shows as `side` under
`sequential`, towards max(updates, rollout). On a CPU the side stream is the one stream: the times are no claim.
"""

from __future__ import annotations

import argparse
import inspect
import statistics
import time

import jax
import jax.numpy as jnp
from jax._src import config as jax_config
from jax._src.core import MemorySpace
from jax.experimental import compute_on

from mjx_assist.studies.jsonl import emit
from mjx_assist.training import compile_options

VARIANTS = ("updates", "rollout", "sequential", "side", "side_branch", "side_sizes")


def side_stream(fn):
    """fn as one call that XLA runs on GPU stream 1, waiting for its inputs there and for its results where they are
    used; on another backend jax.jit(fn), so that its programs and cache keys stay the same."""
    if compile_options._default_platform() != "gpu":
        return jax.jit(fn)

    def unannotated(*args):
        # compute_on traces fn under its compute type, and JAX then annotates every op inside, each of which XLA
        # 0.11 wraps in an async call of its own (and aborts on a parameter: docs/benchmarks.md, next18): traced
        # without it, the annotation stays on the one call around fn
        state = getattr(jax_config, "compute_on_context_manager", None)
        if state is None:  # a JAX without the setting: its own marks
            return fn(*args)
        previous = state.swap_local(None)
        try:
            return fn(*args)
        finally:
            state.set_local(previous)

    # the functional form: compute_on2 up to JAX 0.10, compute_on from 0.11 (where the context manager went)
    call = compute_on.compute_on
    if "out_memory_spaces" not in inspect.signature(call).parameters:
        call = compute_on.compute_on2
    return call(unannotated, compute_type="gpu_stream:1", out_memory_spaces=MemorySpace.Device)


def make_parts(batch: int, width: int, steps: int, envs: int, iterations: int):
    """(updates(params, x, sizes, branch) -> params, rollout(state, trips) -> state) and their inputs."""

    def loss(params, x):
        h = x
        for w in params[:-1]:
            h = jax.nn.relu(h @ w)
        return jnp.mean((h @ params[-1]) ** 2)

    def updates(params, x, sizes, branch):
        def step(p, i):
            if sizes is not None:  # an index drawn below the size, as a replay buffer's sample
                rows = jax.random.randint(jax.random.PRNGKey(0), (batch,), 0, jnp.maximum(sizes[0], 1))
                xi = x[rows % x.shape[0]]
            else:
                xi = x
            grads = jax.grad(loss)(p, xi)
            p = [w - 1e-3 * g for w, g in zip(p, grads)]
            if branch:
                p = jax.lax.cond(i % 5 == 0, lambda q: [w * 0.999 for w in q], lambda q: q, p)
            return p, None

        return jax.lax.scan(step, params, jnp.arange(steps))[0]

    def rollout(state, trips):
        def body(c):
            s, k = c
            return jnp.tanh(s * 1.01 + 0.01), k + 1

        return jax.lax.while_loop(lambda c: c[1] < trips, body, (state, jnp.zeros((), jnp.int32)))[0]

    k = jax.random.split(jax.random.PRNGKey(1), 4)
    params = [jax.random.normal(k[i], (width, width)) / width ** 0.5 for i in range(3)] + [
        jax.random.normal(k[3], (width, 1)) / width ** 0.5]
    inputs = {"params": params, "x": jnp.ones((batch, width)), "sizes": jnp.full((3,), batch, jnp.int32),
              "state": jnp.zeros((envs, 64)), "trips": jnp.asarray(iterations, jnp.int32)}
    return updates, rollout, inputs


def program(variant: str, updates, rollout):
    """The variant's jitted program of (params, x, sizes, state, trips)."""
    branch, sizes_used = variant == "side_branch", variant == "side_sizes"
    upd = lambda p, x, s: updates(p, x, s if sizes_used else None, branch)  # noqa: E731
    if variant == "updates":
        return jax.jit(lambda p, x, s, st, t: upd(p, x, s))
    if variant == "rollout":
        return jax.jit(lambda p, x, s, st, t: rollout(st, t))
    if variant == "sequential":
        return jax.jit(lambda p, x, s, st, t: (upd(p, x, s), rollout(st, t)))
    side = side_stream(upd)
    return jax.jit(lambda p, x, s, st, t: (side(p, x, s), rollout(st, t)))


def measure(variant: str, parts, calls: int) -> dict:
    updates, rollout, inputs = parts
    args = (inputs["params"], inputs["x"], inputs["sizes"], inputs["state"], inputs["trips"])
    f = program(variant, updates, rollout)
    try:
        t0 = time.perf_counter()
        jax.block_until_ready(f(*args))
        first = time.perf_counter() - t0
    except Exception as e:  # noqa: BLE001 - XLA's error is the result
        return {"variant": variant, "compiled": False, "error": f"{type(e).__name__}: {str(e)[:600]}"}
    times = []
    for _ in range(calls):
        t0 = time.perf_counter()
        jax.block_until_ready(f(*args))
        times.append(time.perf_counter() - t0)
    return {"variant": variant, "compiled": True, "first_call_s": first, "median_s": statistics.median(times)}


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--batch", type=int, default=4096, help="the updates' batch")
    p.add_argument("--width", type=int, default=256, help="the MLP's width")
    p.add_argument("--steps", type=int, default=256, help="update steps")
    p.add_argument("--envs", type=int, default=12288, help="the rollout's rows")
    p.add_argument("--iterations", type=int, default=2000, help="the rollout's while-loop trips")
    p.add_argument("--calls", type=int, default=5, help="timed calls per variant")
    p.add_argument("--variants", nargs="+", default=list(VARIANTS), choices=VARIANTS)
    p.add_argument("--out", help="append JSON lines here")
    args = p.parse_args(argv)
    if min(args.batch, args.width, args.steps, args.envs, args.iterations, args.calls) < 1:
        p.error("every size must be at least 1")
    parts = make_parts(args.batch, args.width, args.steps, args.envs, args.iterations)
    device = jax.devices()[0].device_kind
    for variant in args.variants:
        row = {**measure(variant, parts, args.calls), "device": device, "backend": jax.default_backend(),
               **{k: getattr(args, k) for k in ("batch", "width", "steps", "envs", "iterations")}}
        emit(row, args.out)


if __name__ == "__main__":
    main()

"""Where the env's time goes on MuJoCo Warp: the same physics substep timed in three layers, from the same
start states (the env's own resets), at one batch size.

    python -m mjx_assist.studies.warp_profile --robot jaco --batch 8192 32768 --out docs/bench/warp_profile.jsonl

1. `warp`: MuJoCo Warp's own `step` on its own arrays, many substeps captured as one CUDA graph (on a GPU):
   the physics alone, at the least overhead Warp allows.
2. `mjx`: `mjx.step` with impl="warp" under `jax.vmap`, a `lax.scan` of substeps: the same kernels called
   through JAX (its FFI), as the env calls them.
3. `env`: the whole env step (servo, five substeps, kinematics, contact forces, reward, observation),
   counted in substeps.

Zero controls in layers 1 and 2 (the servo's torques are the env's own part). Every timed call of each layer
starts from the same states, with the same contacts and constraint rows; the first two substeps of layers 1 and
2 agree bit for bit (on CPU, tests/test_warp.py), and then part: 2e-3 rad by the fifth on Jaco, where layer 2
stays within 1e-4 of C MuJoCo. After a substep the two differ only in fields that MJX's call does not hand back
(which trees are awake, the factorisation's inverse diagonal); which of them parts the trajectories is not
known. The counts of contacts and constraint rows stay about equal: the same work. On a GPU, `--trace` also
records MuJoCo Warp's event trace of layer 1 (milliseconds per substep in each of its stages: collision,
constraint, solver, ...). `--device-trace DIR` records one timed call of each layer with `jax.profiler` (on a
GPU its CUDA kernels, Warp's included) and adds the kernels' busy time, the span and the kernels by time:
whether layer 2 runs more kernels, slower ones, or leaves the device idle. `--warp-graph warp warp_staged ...`
repeats the layers with each way of launching Warp's kernels from JAX (envs/physics.py WARP_GRAPHS; "default" is
MJX's choice: "warp" on a GPU). In the JAX layers each row also counts the CUDA graphs Warp captured during the
timed calls, per substep (`warp_captures_per_substep`), and the graphs MJX's Warp calls hold afterwards in the
"warp" mode's caches (`warp_graphs_cached`; the staged modes keep their one graph per call site elsewhere): in
the "warp" mode a call replays its graph only for buffer addresses it has captured before (at most 32 per call
site, warp/_src/jax/ffi.py), and each new capture runs MuJoCo Warp's Python launch code on the host while the
GPU waits; the staged modes capture once per call site and copy JAX's buffers through staging arrays. Prints one
JSON line per layer, batch and graph mode (layers 1 and 2 with their contacts per env at the last substep: the
same work); `--out` appends them.
"""

from __future__ import annotations

import argparse
import collections
import contextlib
import os
import time

import jax
import jax.numpy as jnp
import mujoco
import numpy as np
from mujoco import mjx

from mujoco.mjx.third_party import mujoco_warp as mjw
from mujoco.mjx.third_party.mujoco_warp._src import warp_util

from mjx_assist.envs import ROBOTS, make_env
from mjx_assist.envs.control import SUBSTEPS
from mjx_assist.envs.physics import WARP_CUDA_GRAPHS, WARP_GRAPHS
from mjx_assist.studies.bench import make_rollout
from mjx_assist.studies.jsonl import emit
from mjx_assist.studies.trace_summary import device_events

LAYERS = ("warp", "mjx", "env")


def start_states(env, batch: int, seed: int = 0):
    """The env's own resets (arm poses of its init bank, food in the spoon): its batched mjx.Data."""
    states = jax.jit(jax.vmap(env.reset))(jax.random.split(jax.random.PRNGKey(seed), batch))
    return states.data.replace(ctrl=jnp.zeros_like(states.data.ctrl))


class WarpLayer:
    """Layer 1: MuJoCo Warp's step on its own Data, sized as the env sizes it."""

    def __init__(self, env, data):
        import warp as wp

        self.wp, mjm = wp, env.mj_model["male"]
        batch, physics = data.qpos.shape[0], env.physics
        mjd = mujoco.MjData(mjm)
        self.m = mjw.put_model(mjm)
        # as the env's model: the solver's iteration limit, which the scenes reach by design, is not
        # reported (on a GPU it printed a line per substep, 28 MB of log in a minute, 2026-12-22)
        self.m.opt.warn_overflow = physics._lost
        self.d = mjw.put_data(mjm, mjd, nworld=batch, naconmax=physics.ncon * batch, njmax=physics.nefc)
        # the state that a step reads: positions, velocities and the solver's warm start (with the scenes'
        # few solver iterations the warm start changes the step)
        self.start = {}
        for name in ("qpos", "qvel", "qacc_warmstart", "mocap_pos", "mocap_quat"):
            value = np.asarray(getattr(data, name), np.float32)
            if value.size:
                getattr(self.d, name).assign(value)
                self.start[name] = wp.clone(getattr(self.d, name))
        self.cuda = wp.get_device().is_cuda

    def restore(self):
        """Back to the start states. Every timed call starts there, as layer 2's do: with zero controls the
        contacts end by about the 100th substep (Jaco, CPU, 8 envs), so a layer that stepped on from its
        warm-up would time contact-free physics (it did until 2026-12-24)."""
        for name, value in self.start.items():
            self.wp.copy(getattr(self.d, name), value)

    def step(self):
        mjw.step(self.m, self.d)

    def run(self, substeps: int):
        """Returns a callable that steps `substeps` times from the start states (a CUDA graph on a GPU, the
        restoring copies inside it: a few small arrays)."""
        wp = self.wp
        for _ in range(substeps):
            self.step()  # builds the kernels once, outside any timing
        wp.synchronize()
        if not self.cuda:
            def again():
                self.restore()
                for _ in range(substeps):
                    self.step()
                wp.synchronize()
            return again
        with wp.ScopedCapture() as capture:
            self.restore()
            for _ in range(substeps):
                self.step()
        return lambda: (wp.capture_launch(capture.graph), wp.synchronize())

    def trace(self, substeps: int) -> dict:
        """Milliseconds per substep in each traced stage of `step` (a GPU only: Warp's events are CUDA's), from
        the start states."""
        self.restore()
        with warp_util.EventTracer() as tracer:
            for _ in range(substeps):
                self.step()
            self.wp.synchronize()
            return _flatten(tracer.trace(), substeps)

    def qpos(self):
        return self.d.qpos.numpy()


def _flatten(trace: dict, substeps: int, prefix: str = "") -> dict:
    out = {}
    for name, (events, sub) in trace.items():
        out[prefix + name] = round(float(np.sum(events)) / substeps, 4)
        out.update(_flatten(sub, substeps, prefix + name + "/"))
    return out


def mjx_layer(env, substeps: int):
    """Layer 2: jit(scan of vmap(mjx.step)) on the env's batched Data, zero controls, the male scene."""
    m = env.physics.models["male"]

    @jax.jit
    def fn(data):
        return jax.lax.scan(lambda d, _: (jax.vmap(mjx.step, (None, 0))(m, d), None), data, None,
                            length=substeps)[0]

    return fn


def device_trace(call, trace_dir, top: int = 10) -> dict:
    """One `call` traced under `trace_dir`: its kernels (a GPU) or XLA ops (a CPU) as event count, summed
    milliseconds, span, and the `top` kernels by time (name, ms, count)."""
    with jax.profiler.trace(str(trace_dir)):
        call()
    events = device_events(trace_dir)
    if not events:
        return {"events": 0}
    ms, count = collections.Counter(), collections.Counter()
    for _, _, dur, kernel in events:
        ms[kernel[:120]] += dur / 1e6
        count[kernel[:120]] += 1
    span = (max(e[1] + e[2] for e in events) - min(e[1] for e in events)) / 1e6
    return {"events": len(events), "busy_ms": round(sum(ms.values()), 3), "span_ms": round(span, 3),
            "top": [{"kernel": k, "ms": round(v, 3), "events": count[k]} for k, v in ms.most_common(top)]}


@contextlib.contextmanager
def counting_captures():
    """Counts, in its one-element list, the CUDA graphs Warp launches right after capturing them in the block:
    in MJX's "warp" graph mode, the calls that found no graph for their buffers (a replay launches through
    Warp's C API instead)."""
    import warp as wp

    count, launch = [0], wp.capture_launch

    def counted(*args, **kwargs):
        count[0] += 1
        return launch(*args, **kwargs)

    wp.capture_launch = counted
    try:
        yield count
    finally:
        wp.capture_launch = launch


def cached_graphs() -> int:
    """The CUDA graphs all of MJX's Warp calls hold captured now in the "warp" mode's caches."""
    from mujoco.mjx.warp import ffi

    return sum(c.graph_cache_size for c in ffi._JAX_CALLABLE_VARIADIC_TUPLE_REGISTRY.values())


def time_best(call, repeats: int) -> float:
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        call()
        best = min(best, time.perf_counter() - t0)
    return best


def profile(robot: str, batch: int, substeps: int, repeats: int, trace: bool, trace_dir=None,
            warp_graph: str | None = None, deterministic: bool = False) -> list[dict]:
    env = make_env(robot, impl="warp", worlds=batch, warp_graph=warp_graph, warp_deterministic=deterministic)
    data = start_states(env, batch)
    device = jax.devices()[0].device_kind
    rows = []

    def row(layer, seconds, call, **extra):
        if trace_dir:
            extra["device_trace"] = device_trace(
                call, os.path.join(trace_dir, f"{robot}-{layer}-{batch}-{warp_graph or 'default'}"))
        rows.append({"robot": robot, "layer": layer, "batch": batch, "substeps": substeps, "device": device,
                     "warp_graph": warp_graph or "default", "warp_deterministic": deterministic,
                     "physics_steps_per_s": round(batch * substeps / seconds),
                     "env_steps_per_s": round(batch * substeps / seconds / SUBSTEPS), **extra})

    warp = WarpLayer(env, data)
    again = warp.run(substeps)
    seconds = time_best(again, repeats)
    # the contacts per env at the timed call's last substep: whether the two physics layers did the same work
    row("warp", seconds, again, contacts_per_env_at_end=float(warp.d.nacon.numpy()[0]) / batch,
        **({"trace_ms_per_substep": warp.trace(substeps)} if trace else {}))

    def timed(call, substeps_per_call):
        with counting_captures() as captures:
            seconds = time_best(call, repeats)
        return seconds, {"warp_captures_per_substep": captures[0] / (repeats * substeps_per_call),
                         "warp_graphs_cached": cached_graphs()}

    fn = mjx_layer(env, substeps)
    end = jax.block_until_ready(fn(data))
    call = lambda: jax.block_until_ready(fn(data))
    seconds, graphs = timed(call, substeps)
    row("mjx", seconds, call, contacts_per_env_at_end=float(np.asarray(end._impl.nacon).ravel()[0]) / batch,
        **graphs)

    steps = max(substeps // SUBSTEPS, 1)  # whole env steps
    rollout = make_rollout(env, batch, steps)
    jax.block_until_ready(rollout(jax.random.PRNGKey(0)))
    call = lambda: jax.block_until_ready(rollout(jax.random.PRNGKey(1)))
    seconds, graphs = timed(call, SUBSTEPS * steps)
    row("env", seconds * substeps / (SUBSTEPS * steps), call, **graphs)  # per substep, as the others
    return rows


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--robot", nargs="+", default=["jaco"])
    p.add_argument("--batch", nargs="+", type=int, default=[8192, 32768])
    p.add_argument("--substeps", type=int, default=50, help=f"physics substeps per timed call (env steps x {SUBSTEPS})")
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--trace", action="store_true", help="MuJoCo Warp's event trace of its step (GPU only)")
    p.add_argument("--warp-graph", nargs="+", default=["default"], choices=["default", *WARP_GRAPHS],
                   help="how the JAX layers launch Warp's kernels (envs/physics.py WARP_GRAPHS), one run each")
    p.add_argument("--device-trace", metavar="DIR", help="trace one call of each layer under DIR (jax.profiler) "
                   "and add its kernels by time")
    p.add_argument("--warp-deterministic", action="store_true",
                   help="Warp's run-to-run deterministic kernels in every layer (one setting per process)")
    p.add_argument("--out", help="append JSON lines here")
    args = p.parse_args(argv)
    for r in args.robot:
        if r not in ROBOTS:
            p.error(f"unknown robot {r!r}; valid: {', '.join(ROBOTS)}")
    if min(args.batch) < 1 or args.substeps < SUBSTEPS or args.repeats < 1:
        p.error(f"--batch and --repeats must be at least 1, --substeps at least {SUBSTEPS} (one env step)")
    if args.trace and jax.default_backend() != "gpu":
        p.error("--trace needs a GPU (MuJoCo Warp's event trace times CUDA events)")
    cuda_only = sorted(set(args.warp_graph) & set(WARP_CUDA_GRAPHS))
    if cuda_only and jax.default_backend() != "gpu":
        p.error(f"--warp-graph {' '.join(cuda_only)} needs a GPU (Warp captures CUDA graphs); "
                "here: default, jax or none")
    for robot in args.robot:
        for batch in args.batch:
            for graph in args.warp_graph:
                rows = profile(robot, batch, args.substeps, args.repeats, args.trace, args.device_trace,
                               None if graph == "default" else graph, args.warp_deterministic)
                for r in rows:
                    emit(r, args.out)


if __name__ == "__main__":
    main()

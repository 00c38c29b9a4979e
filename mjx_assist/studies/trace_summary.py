"""Where a compiled program's device time goes: a `jax.profiler` trace of it, summed per named scope.

The trainers name the parts of an epoch (`jax.named_scope`: "rollout", "updates"); XLA keeps those names in
each instruction's metadata (op_name). A trace records every kernel (on a GPU) or thunk (on CPU) with the
instruction it ran (the "hlo_op" stat, else its name); this module maps each back to the first scope its
op_name holds and sums duration and count per scope. The span from the first event's start to the last
one's end, against the sum of the durations, says how much of the wall time the device was busy.

Used by `studies/bench_train.py --profile DIR`.
"""

from __future__ import annotations

import collections
import pathlib
import re

from jax.profiler import ProfileData

_INSTRUCTION = re.compile(r"^\s*(?:ROOT\s+)?%?([\w.\-]+)\s*=")
_OP_NAME = re.compile(r'op_name="([^"]*)"')
_COMPUTATION = re.compile(r"^(?:ENTRY\s+)?%?[\w.\-]+\s.*\{\s*$")


def op_scopes(hlo_text: str, scopes) -> dict[str, str]:
    """{instruction name: scope} for a compiled module's text (`Compiled.as_text()`): the first of `scopes`
    that an instruction's op_name path holds as a component. An instruction XLA added (copies, without
    op_name) takes its computation's scope where at least 80 % of that computation's named instructions
    share one."""
    out, members = {}, []
    for line in hlo_text.splitlines():
        if _COMPUTATION.match(line) and "=" not in line.split("{")[0].split("(")[0]:
            members.append([])
            continue
        m = _INSTRUCTION.match(line)
        if not m or not members:
            continue
        name, scope = m.group(1), None
        op_name = _OP_NAME.search(line)
        if op_name:
            parts = op_name.group(1).split("/")
            scope = next((s for s in scopes if s in parts), None)
        members[-1].append((name, scope))
    for computation in members:
        named = collections.Counter(s for _, s in computation if s)
        common = named.most_common(1)
        fallback = common[0][0] if common and common[0][1] >= 0.8 * sum(named.values()) else None
        for name, scope in computation:
            if scope or fallback:
                out[name] = scope or fallback
    return out


def device_events(trace_dir):
    """(instruction, start_ns, duration_ns, kernel name) of every kernel or op run of the newest trace under
    `trace_dir` (the kernel's name tells e.g. a TF32 GEMM from a float32 one): the
    GPU planes' events where there are any, else the host's XLA op events (a CPU run). Only innermost
    events count: on CPU a loop's or branch's event encloses those of its body, which would count twice."""
    files = sorted(pathlib.Path(trace_dir).rglob("*.xplane.pb"), key=lambda f: f.stat().st_mtime)
    if not files:
        raise FileNotFoundError(f"no profiler trace under {trace_dir}")
    data = ProfileData.from_file(str(files[-1]))
    device, host = [], []
    for plane in data.planes:
        on_device = plane.name.startswith("/device:")
        if not (on_device or plane.name == "/host:CPU"):
            continue
        for line in plane.lines:
            if on_device and not line.name.lower().startswith("stream"):
                continue  # a device plane's derived lines (modules, ops, steps) repeat its kernels
            events = []
            for ev in line.events:
                stats = dict(ev.stats)
                if on_device or "hlo_op" in stats:  # on the host, only XLA's ops (not python, thread pools)
                    events.append((str(stats.get("hlo_op", ev.name)), int(ev.start_ns), int(ev.duration_ns),
                                   str(ev.name)))
            (device if on_device else host).extend(_innermost(events))
    return device or host


def _innermost(events):
    """The events of one line that enclose no other event of it."""
    events = sorted(events, key=lambda e: (e[1], -e[2]))
    parent, stack = [False] * len(events), []
    for i, (_, start, dur, _) in enumerate(events):
        while stack and events[stack[-1]][1] + events[stack[-1]][2] <= start:
            stack.pop()
        if stack:
            parent[stack[-1]] = True
        stack.append(i)
    return [e for e, p in zip(events, parent) if not p]


def _kernel_name(name: str) -> str:
    return name.replace(".", "_").replace("-", "_")


def summarize(trace_dir, hlo_text: str, scopes=("rollout", "updates"), top: int = 12) -> dict:
    """Per scope (and "other"): device milliseconds, event count and the idle milliseconds before its events
    (a gap in which no kernel ran counts for the scope of the kernel that ends it: where the device waits, on
    the host or on a branch's round trip); the busy milliseconds, the span and the `top` instructions by time,
    of one trace of the program whose compiled text is `hlo_text`."""
    where = op_scopes(hlo_text, scopes)
    events = device_events(trace_dir)
    per = {s: [0.0, 0] for s in (*scopes, "other")}
    by_op = collections.Counter()
    kernels = collections.defaultdict(collections.Counter)  # per instruction: its kernels' names and counts
    # On a GPU, kernels replayed from a command buffer (a CUDA graph) report the buffer as their instruction. A
    # fused kernel's own name is then its fusion's instruction name ("." and "-" written "_"); the buffer's other
    # kernels (cuBLAS GEMMs, copies) take the scope that most of its named kernels' time has.
    kernel_scope = {_kernel_name(k): v for k, v in where.items()}

    def own(name, kernel):
        for n in (name, name.split(":")[0]):
            if n in where:
                return name, where[n]
        return (kernel, kernel_scope[_kernel_name(kernel)]) if _kernel_name(kernel) in kernel_scope else (name, None)

    resolved = [own(name, kernel) for name, _, _, kernel in events]
    named_in_buffer = collections.defaultdict(collections.Counter)
    for (name, _, dur, _), (op, scope) in zip(events, resolved):
        if scope and op != name:
            named_in_buffer[name][scope] += dur
    buffer_scope = {name: c.most_common(1)[0][0] for name, c in named_in_buffer.items()}
    idle = dict.fromkeys(per, 0.0)  # per scope: the device's idle time just before its events
    order = sorted(range(len(events)), key=lambda i: events[i][1])
    reached = None  # the latest end of any event so far (the streams' events may overlap)
    for i in order:
        (name, start, dur, kernel), (op, scope) = events[i], resolved[i]
        scope = scope or buffer_scope.get(name, "other")
        where.setdefault(op, scope)
        per[scope][0] += dur / 1e6
        per[scope][1] += 1
        by_op[op] += dur / 1e6
        kernels[op][kernel] += 1
        if reached is not None and start > reached:
            idle[scope] += (start - reached) / 1e6
        reached = start + dur if reached is None else max(reached, start + dur)
    start = min(e[1] for e in events)
    end = max(e[1] + e[2] for e in events)
    return {"events": len(events), "busy_ms": sum(v[0] for v in per.values()), "span_ms": (end - start) / 1e6,
            "scopes": {s: {"ms": round(ms, 3), "events": n, "idle_before_ms": round(idle[s], 3)}
                       for s, (ms, n) in per.items()},
            "top": [{"op": op, "ms": round(ms, 3), "events": kernels[op].total(), "scope": where.get(op, "other"),
                     "kernel": kernels[op].most_common(1)[0][0][:120]} for op, ms in by_op.most_common(top)]}

"""The feeding env's two physics backends: MJX's JAX implementation and MuJoCo Warp (`impl`).

The servo, reward, observation and bookkeeping are one code path over `mjx.Data`; what differs between the
backends is here: how the scenes go to the device, the dense inertia the servo reads, the contact forces the
reward reads, and (Warp only) the contact and constraint capacities and their overflow.

MuJoCo Warp keeps the contacts of every environment of one batched call in one shared buffer (`naconmax`
slots for all of them, each tagged with its world) and the constraint rows per environment (`njmax` each).
Both are sized from the scene here: the candidate geom pairs its broadphase can report, times the most
contacts Warp's collider makes for each pair, times `worlds`, the most environments stepped together.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
import mujoco
import numpy as np
from mujoco import mjx
from mujoco.mjx._src import support

IMPLS = ("jax", "warp")
# How MJX's FFI call launches MuJoCo Warp's kernels (warp.JaxCallableGraphMode): "warp" captures them as a CUDA
# graph of Warp's own and replays it for buffer addresses it has captured before (MJX's default on a GPU), the
# two "warp_staged" modes capture one graph per call on staging buffers and copy JAX's buffers in and out (inside
# the graph, or around it: "_ex"), "jax" lets XLA capture them into its own command buffers (MJX's default on a
# CPU), "none" launches them one by one. The three "warp" modes are CUDA only.
WARP_GRAPHS = ("warp", "warp_staged", "warp_staged_ex", "jax", "none")
WARP_CUDA_GRAPHS = ("warp", "warp_staged", "warp_staged_ex")

# The most contacts MuJoCo Warp's primitive colliders return per geom pair (collision_primitive_core.py: the
# length of each function's distance vector); keys are sorted mjtGeom pairs.
_G = mujoco.mjtGeom
_WARP_PAIR_CONTACTS = {
    (_G.mjGEOM_PLANE, _G.mjGEOM_SPHERE): 1, (_G.mjGEOM_PLANE, _G.mjGEOM_CAPSULE): 2,
    (_G.mjGEOM_PLANE, _G.mjGEOM_ELLIPSOID): 1, (_G.mjGEOM_PLANE, _G.mjGEOM_CYLINDER): 4,
    (_G.mjGEOM_PLANE, _G.mjGEOM_BOX): 8, (_G.mjGEOM_SPHERE, _G.mjGEOM_SPHERE): 1,
    (_G.mjGEOM_SPHERE, _G.mjGEOM_CAPSULE): 1, (_G.mjGEOM_SPHERE, _G.mjGEOM_CYLINDER): 1,
    (_G.mjGEOM_SPHERE, _G.mjGEOM_BOX): 1, (_G.mjGEOM_CAPSULE, _G.mjGEOM_CAPSULE): 2,
    (_G.mjGEOM_CAPSULE, _G.mjGEOM_BOX): 2, (_G.mjGEOM_BOX, _G.mjGEOM_BOX): 8,
}


def make_physics(impl: str, mj_models: dict, worlds: int | None = None, warp_graph: str | None = None,
                 deterministic: bool = False):
    """The backend `impl` ("jax" or "warp") for the compiled scenes {gender: MjModel}. `worlds` (Warp only):
    the most environments one batched call steps together (all seeds); it sizes Warp's shared contact
    buffer. `warp_graph` (Warp only): one of WARP_GRAPHS, None for MJX's default. `deterministic` (Warp only):
    compile MuJoCo Warp's kernels in Warp's run-to-run deterministic mode (set_warp_determinism). One-line
    ValueError for an unknown impl or a bad `worlds` or `warp_graph`."""
    if impl not in IMPLS:
        raise ValueError(f"unknown impl {impl!r}; valid: {', '.join(IMPLS)}")
    if impl == "jax":
        if worlds is not None or warp_graph is not None or deterministic:
            raise ValueError("worlds, warp_graph and deterministic are MuJoCo Warp's settings; the jax impl takes none")
        return JaxPhysics(mj_models)
    if not isinstance(worlds, int) or isinstance(worlds, bool) or worlds < 1:
        raise ValueError(f"impl 'warp' needs worlds, the most envs stepped together, an integer >= 1; got {worlds!r}")
    if warp_graph is not None and warp_graph not in WARP_GRAPHS:
        raise ValueError(f"unknown warp_graph {warp_graph!r}; valid: {', '.join(WARP_GRAPHS)}")
    if warp_graph in WARP_CUDA_GRAPHS and jax.default_backend() != "gpu":
        raise ValueError(f"warp_graph {warp_graph!r} captures CUDA graphs: it needs a GPU (here: 'jax' or 'none')")
    return WarpPhysics(mj_models, worlds, warp_graph, deterministic)


# The determinism every Warp env of this process was made with (Warp's modules are the process's: one setting)
_WARP_DETERMINISM: list[bool] = []


def set_warp_determinism(deterministic: bool):
    """Compile MuJoCo Warp's kernels in Warp's RUN_TO_RUN mode (`deterministic`) or its default. On a GPU
    MuJoCo Warp hands out contact slots and constraint rows through atomic counters and sums forces with atomic
    adds, so two runs of one seed part from the first step (docs/benchmarks.md, studies/repeat.py); in
    RUN_TO_RUN mode Warp orders each such atomic by thread (two passes for counters, a sort before each sum),
    at a cost in speed. Warp takes that launch path on CUDA devices only: on a CPU the mode changes nothing.
    Measured on a GPU with warp-lang 1.18 it neither repeats a seed nor stays finite (docs/benchmarks.md;
    its record buffer for MuJoCo Warp's `_M` kernel overflows, and Warp checks for that only outside a graph
    capture). The mode is a Warp module option, and the modules are shared by the whole process: the first
    Warp env sets it, and an env asking for the other is a one-line ValueError."""
    import warp as wp

    if _WARP_DETERMINISM and _WARP_DETERMINISM[0] != deterministic:
        raise ValueError(f"this process steps MuJoCo Warp with deterministic={_WARP_DETERMINISM[0]}; Warp's "
                         "kernels are shared by the process, so one setting per process")
    mode = wp.DeterministicMode.RUN_TO_RUN if deterministic else wp.DeterministicMode.NOT_GUARANTEED
    wp.config.deterministic = mode  # the modules made from here on: most of MuJoCo Warp's, at its first step
    for module in list(wp._src.context.user_modules.values()):  # those made at import
        if module.options.get("deterministic") != mode:
            wp.set_module_options({"deterministic": mode}, module)
    if not _WARP_DETERMINISM:
        _WARP_DETERMINISM.append(deterministic)


class JaxPhysics:
    impl = "jax"
    worlds = None

    def __init__(self, mj_models: dict):
        self.models = {g: mjx.put_model(m) for g, m in mj_models.items()}
        self.data0 = mjx.make_data(mj_models["male"])

    def full_m(self, m, d):
        return support.full_m(m, d)

    def frictionless_contacts(self, d):
        """(normal force, geom 1, geom 2) of each contact slot; zero force where the slot holds no
        penetrating frictionless contact (the explicit pairs the force terms read)."""
        con = d._impl.contact
        force = d._impl.efc_force[np.maximum(con.efc_address, 0)] * (con.dim == 1) * (con.dist < 0)
        return force, con.geom[:, 0], con.geom[:, 1]

    def overflow(self, d):
        # MJX-JAX has a static slot for every contact the scene can make: nothing can be lost
        return jnp.zeros((), bool)

    def contact_slots(self, d):
        """Every contact slot of a batched Data, flat over the batch: (distance, geom pair [N, 2], env, live);
        pairs apart have positive distances. Here each env has a static slot per candidate contact."""
        con = d._impl.contact
        batch, slots = con.dist.shape
        world = jnp.broadcast_to(jnp.arange(batch)[:, None], (batch, slots)).reshape(-1)
        return con.dist.reshape(-1), con.geom.reshape(-1, 2), world, jnp.ones(batch * slots, bool)


class WarpPhysics:
    impl = "warp"

    def __init__(self, mj_models: dict, worlds: int, graph: str | None = None, deterministic: bool = False):
        import warp as wp
        from mujoco.mjx.third_party.mujoco_warp._src.types import ConstraintType, OverflowType

        set_warp_determinism(deterministic)
        self.worlds, self.deterministic = worlds, deterministic
        # the same flags as the errors the env reports; not the solver's iteration limit, which the scenes
        # reach by design (opt.iterations is small, as under MJX-JAX, which runs it silently)
        self._lost = int(OverflowType.NEFC | OverflowType.NJMAX_NNZ | OverflowType.BROADPHASE
                         | OverflowType.NARROWPHASE | OverflowType.CCD | OverflowType.NVMAX)
        mode = None if graph is None else getattr(wp.JaxCallableGraphMode, graph.upper())
        self.graph = graph
        self.models = {g: _warn_only(mjx.put_model(m, impl="warp", graph_mode=mode), self._lost)
                       for g, m in mj_models.items()}
        male = mj_models["male"]
        self.ncon, self.nefc = capacity(male, self.models["male"])
        self.data0 = mjx.make_data(male, impl="warp", naconmax=self.ncon * worlds, njmax=self.nefc)
        self.naconmax, self.njmax = self.ncon * worlds, self.nefc
        # Warp's M is the lower triangle in CSR form (M_rownnz, M_colind), whatever the Jacobian setting
        self._m_rows = np.repeat(np.arange(male.nv), male.M_rownnz)
        self._m_cols = np.asarray(male.M_colind)
        self.nv = male.nv
        self._frictionless = int(ConstraintType.CONTACT_FRICTIONLESS)

    def full_m(self, m, d):
        mat = jnp.zeros((self.nv, self.nv)).at[self._m_rows, self._m_cols].set(d._impl.M)
        return mat + jnp.tril(mat, -1).T

    def frictionless_contacts(self, d):
        """As JaxPhysics's, read through this env's constraint rows: each contact row names its contact
        (efc id) in the buffer all envs share, so no env reads another's contacts."""
        i = d._impl
        c = jnp.clip(i.efc__id, 0, self.naconmax - 1)
        live = (jnp.arange(self.njmax) < i.nefc) & (i.efc__type == self._frictionless)
        force = jnp.where(live & (i.contact__dist[c] < 0), i.efc__force, 0.0)
        return force, i.contact__geom[c, 0], i.contact__geom[c, 1]

    def overflow(self, d):
        """True where a buffer was too small this call (contacts or constraint rows lost). Warp flags it in
        `step` only; the counts catch `forward` too."""
        i = d._impl
        return ((i.nacon[0] > self.naconmax) | (i.ncollision[0] > self.naconmax) | (i.nefc > self.njmax)
                | ((i.overflow & self._lost) != 0))

    def contact_slots(self, d):
        """As JaxPhysics's, from the buffer all envs share: its first nacon slots are live, each tagged with
        its env (worldid)."""
        i = d._impl
        live = jnp.arange(self.naconmax) < i.nacon[0]
        return i.contact__dist, i.contact__geom, i.contact__worldid, live


def _warn_only(model, flags: int):
    opt = model.opt
    return model.replace(opt=opt.replace(_impl=opt._impl.replace(warn_overflow=flags)))


def capacity(mj: mujoco.MjModel, warp_model) -> tuple[int, int]:
    """(contacts, constraint rows) one env of the scene can need at most under MuJoCo Warp: every candidate
    pair of its broadphase (after contype/conaffinity, parent and exclude filtering, explicit pairs too)
    touching with the most contacts its collider makes, each with the rows of its condim, plus the
    scene's limit, friction-loss and equality rows where they are enabled."""
    impl = warp_model._impl
    pairs = np.asarray(impl.nxn_geom_pair_filtered)
    pair_ids = np.asarray(impl.nxn_pairid_filtered)[:, 0]
    pyramidal = mj.opt.cone == mujoco.mjtCone.mjCONE_PYRAMIDAL
    ncon = nefc = 0
    for (g1, g2), pid in zip(pairs, pair_ids):
        types = tuple(sorted((int(mj.geom_type[g1]), int(mj.geom_type[g2]))))
        n = _WARP_PAIR_CONTACTS.get(tuple(_G(t) for t in types))
        if n is None:
            names = " and ".join(_G(t).name for t in types)
            raise ValueError(f"no contact bound for {names} collisions under MuJoCo Warp; add it to physics.py")
        condim = int(mj.pair_dim[pid]) if pid >= 0 else int(max(mj.geom_condim[g1], mj.geom_condim[g2]))
        rows = 1 if condim == 1 else (2 * (condim - 1) if pyramidal else condim)
        ncon += n
        nefc += n * rows
    off, bit = mj.opt.disableflags, mujoco.mjtDisableBit
    if off & (bit.mjDSBL_CONSTRAINT | bit.mjDSBL_CONTACT):
        ncon = nefc = 0
    if not off & bit.mjDSBL_CONSTRAINT:
        if not off & bit.mjDSBL_LIMIT:
            nefc += int(mj.jnt_limited.sum()) + int(mj.tendon_limited.sum())
        if not off & bit.mjDSBL_FRICTIONLOSS:
            nefc += int((mj.dof_frictionloss > 0).sum()) + int((mj.tendon_frictionloss > 0).sum())
        if not off & bit.mjDSBL_EQUALITY:
            rows = {mujoco.mjtEq.mjEQ_CONNECT: 3, mujoco.mjtEq.mjEQ_WELD: 6}
            nefc += sum(rows.get(int(t), 1) for t in mj.eq_type)
    return max(ncon, 1), max(nefc, 1)

"""The frozen config tree of a training run: env, algorithm, run. `TrainConfig.preset("fast")` and
`TrainConfig.preset("paper")` give the two documented starting points; `dataclasses.replace` (or
`cfg.with_run(...)`) derives variants. Every field is validated once, in `TrainConfig.__post_init__`, with a
one-line ValueError that names the field and the valid values.
"""

from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass, field

from mjx_assist.agents.networks import INITS
from mjx_assist.envs.feeding import EPISODE_STEPS, HUMAN_MODES, PHYSICS_PRECISIONS, ROBOT_ANGLES
from mjx_assist.envs.physics import IMPLS, WARP_GRAPHS
from mjx_assist.envs.robots import ROBOTS

PRESETS = ("fast", "paper")
# td3.matmul_precision -> what jax.default_matmul_precision takes ("": leave JAX's setting alone)
MATMUL_PRECISIONS = {"": None, "float32": "float32", "tensorfloat32": "tensorfloat32", "bf16": "BF16_BF16_F32"}


@dataclass(frozen=True)
class EnvConfig:
    robot: str = "jaco"
    """Caregiver robot: pr2, jaco, baxter or sawyer."""
    human: str = "active"
    """"active": the care-receiver is an agent; "static": its head holds still (its action is ignored)."""
    robot_angles: str = "wrapped"
    """How the caregiver observes its arm angles: "wrapped" to [-π, π) as upstream (spec §6, 25 values), or
    "sincos", sine and cosine of each (32 values), a deviation that removes the 2π jumps of Jaco's joints."""
    impl: str = "jax"
    """Physics backend: "jax" (MJX) or "warp" (MuJoCo Warp through MJX; needs warp-lang, the `warp` extra).
    The same scenes and env code; docs/fidelity.md ("MuJoCo Warp backend") lists what differs."""
    matmul_precision: str = ""
    """The env's float32 dot products (MJX's physics, the servo, the reward): "" keeps JAX's setting, which on an
    H100 runs them in TF32 (a 10-bit mantissa; docs/benchmarks.md: it moves single envs' trajectories within a
    step); "float32" computes them in full float32, the physics the CPU parity suite checks."""
    warp_deterministic: bool = False
    """Under impl "warp": compile MuJoCo Warp's kernels in Warp's run-to-run deterministic mode, meant to make a
    seed repeat on a GPU (Warp's default atomics make two runs part from the first step). Measured on a GPU with
    warp-lang 1.18 it does not: some envs' states become non-finite, and it is 6.6x slower (docs/benchmarks.md).
    Kept for later Warp releases. One setting per process (envs/physics.py set_warp_determinism). MJX-JAX
    repeats either way and ignores it."""
    warp_graph: str = ""
    """Under impl "warp": how MJX's calls launch MuJoCo Warp's kernels (envs/physics.py WARP_GRAPHS; "" is MJX's
    choice: "warp" on a GPU). It changes the launches, not what they compute. MJX-JAX ignores it."""


@dataclass(frozen=True)
class PPOConfig:
    """Spinning Up's PPO, used by both agents (the receiver's LPPO adds `LatentConfig`)."""

    hidden: tuple[int, ...] = (64, 64)
    """Hidden units of the tanh MLPs of a plain PPO agent's policy and value."""
    pi_lr: float = 3e-4
    """Adam learning rate of the policy."""
    vf_lr: float = 1e-3
    """Adam learning rate of the value function."""
    gamma: float = 0.99
    """Discount."""
    lam: float = 0.95
    """GAE λ."""
    clip_ratio: float = 0.2
    """PPO clip range of the probability ratio."""
    target_kl: float = 0.01
    """Policy steps stop early once the approximate KL to the rollout policy exceeds 1.5 × target_kl."""
    train_pi_iters: int = 80
    """Most full-batch policy gradient steps per epoch."""
    train_v_iters: int = 80
    """Full-batch value steps per epoch."""
    log_std_init: float = -0.5
    """Initial state-independent log standard deviation of the Gaussian policy."""
    init: str = "spinning_up"
    """Initialisation of every layer of the policy, value and posterior networks: "spinning_up" (PyTorch's
    nn.Linear default, weights and biases from U(-1/sqrt(fan_in), 1/sqrt(fan_in)), as Spinning Up's PPO has)
    or "flax" (lecun-normal kernels, zero biases; this project's init before 2026-12-16)."""
    pi_out_scale: float = 0.01
    """Factor on the initial weights and biases of the policy mean's output layer. Small values start the
    policy with mean actions near zero: a large initial mean drifts the arm and spills the food before
    anything is learned (docs/results.md). 1.0 is the plain init."""


@dataclass(frozen=True)
class LatentConfig:
    """LPPO's latent-conditioned receiver and adversarial style sampling."""

    latent_dim: int = 2
    """Dimension of the receiver's style z ~ U(-1, 1)^d, fixed for an episode."""
    hidden: tuple[int, ...] = (128, 64)
    """Hidden units of the LPPO receiver's policy and value (inputs: observation and z)."""
    alpha: float = 0.2
    """Weight of the mutual-information term α · E[log q(z | s, a)] in the receiver's policy objective."""
    posterior_hidden: tuple[int, ...] = (128, 64)
    """Hidden units of the posterior q(z | s, a), a diagonal Gaussian."""
    posterior_lr: float = 1e-3
    """Adam learning rate of the posterior."""
    train_q_iters: int = 80
    """Full-batch maximum-likelihood steps of the posterior per epoch."""
    epsilon: float = 0.5
    """Probability that an episode's z is chosen adversarially (ppo-lppo-adv only)."""
    candidates: int = 64
    """M: uniform candidates among which the adversary takes the lowest mean receiver value."""
    value_states: int = 128
    """Receiver states drawn (with replacement) from the latest epoch, over which the adversary averages
    V_r(s, z)."""


@dataclass(frozen=True)
class TD3Config:
    """Spinning Up's TD3, used by both agents of the TD3 methods, and LTD3's information step for the
    receiver (Osa, Tangkaratt & Sugiyama 2022). The defaults are the paper preset's: one update of batch 100
    per transition; the fast preset uses larger batches and fewer updates (docs/results.md)."""

    hidden: tuple[int, ...] = (256, 256)
    """Hidden units of the ReLU MLPs of the actor and of each twin critic."""
    pi_lr: float = 1e-3
    """Adam learning rate of the actor, β (0.9, 0.999) (Spinning Up's; the LTD3 reference code's actor and
    critics use 3e-4 and β1 0.5: docs/fidelity.md, "TD3 / LTD3 choices")."""
    q_lr: float = 1e-3
    """Adam learning rate of the twin critics, β (0.9, 0.999) (Spinning Up's)."""
    gamma: float = 0.99
    """Discount (the 200-step time limit bootstraps; only a true terminal would not)."""
    polyak: float = 0.995
    """Target networks move as target ← polyak · target + (1 − polyak) · online, after each actor step."""
    batch_size: int = 100
    """Transitions per gradient update, drawn uniformly from the replay buffer; LTD3's information step
    draws its own batch of this size (as the reference code, whose batch is 256)."""
    update_ratio: float = 1.0
    """Gradient updates per transition collected (Spinning Up: 50 updates every 50 env steps = 1). An epoch
    of num_envs × steps_per_env transitions is followed by round(update_ratio × that) updates, at least one."""
    replay_size: int = 1_000_000
    """Replay capacity per agent and seed, in transitions."""
    start_steps: int = 10_000
    """Env steps per seed with uniform random actions before the policy acts (counted in whole epochs)."""
    update_after: int = 1_000
    """Transitions in the buffer before the first update."""
    act_noise: float = 0.1
    """Standard deviation of the Gaussian exploration noise on the actor's actions (actions are clipped to
    [-1, 1]); both agents, the LTD3 receiver too: Spinning Up's 0.1, where the LTD3 reference code explores
    with 0.2 (docs/fidelity.md)."""
    target_noise: float = 0.2
    """Standard deviation of the target policy smoothing noise."""
    noise_clip: float = 0.5
    """The smoothing noise is clipped to [-noise_clip, noise_clip]."""
    policy_delay: int = 2
    """Critic updates per actor update; the targets move with the actor."""
    average_polyak: float = 0.0
    """A second, slow average of the actor's iterates, kept beside the online actor after each actor step:
    average ← average_polyak · average + (1 − average_polyak) · online; 0: none. It never acts in training.
    With thousands of envs an episode spans tens of thousands of updates, so one snapshot of the online
    actor can be far from the policy whose returns the training curve shows (docs/results.md);
    `eval.py --actor average` plays the average instead (0.9998: about 5 000 actor steps, 10 fast epochs)."""
    embed_max: int = 100
    """LTD3: z is embedded by a linear layer and a ReLU to min(obs_dim, embed_max) units (reference code)."""
    info_every: int = 5
    """LTD3: gradient updates between information steps, counted in updates as the reference code counts
    them, not in env steps (the paper: every 5; the reference code: 4). At one update per transition (the
    paper preset) the two coincide; the fast preset's 1/8 makes it one per 40 transitions."""
    info_lr: float = 3e-4
    """LTD3: Adam learning rate of the information step over the actor and the posterior together."""
    info_b1: float = 0.5
    """LTD3: Adam β1 of the information step (the reference code's (0.5, 0.999); its actor and critics
    have it too, ours keep Spinning Up's 0.9)."""
    info_weight_clip: float = 0.3
    """LTD3: each sample's information loss is weighted by exp(Q − max Q) / mean(exp(Q − max Q)) clipped to
    [1 − clip, 1 + clip], with Q the target critics' min at (s, μ(s, z), z)."""
    posterior_hidden: tuple[int, ...] = (256, 256)
    """LTD3: hidden units of the posterior's ReLU MLP, a regression of z on (s, a)."""
    compute_dtype: str = "float32"
    """The dtype the actors', critics' and posterior's layers compute in: "float32", or "bfloat16" (mixed
    precision: parameters, optimiser state, losses and outputs stay float32; activations and matrix products
    in bfloat16, which halves the activations' memory traffic, most of a fast update's time: docs/benchmarks.md)."""
    branchless_delay: bool = True
    """The update scan steps through policy_delay updates at a time, the actor's step at its fixed place
    among them, instead of branching on the update count at every update (a GPU runs a branch by reading
    its predicate back to the host). The same updates in the same order, equal to float rounding (XLA fuses
    the unrolled steps differently: 9e-8 apart after 5 probe epochs on CPU, tests/test_td3.py); it applies
    where an epoch's updates are a multiple of policy_delay. False: the branch (to time against)."""
    branchless_info: bool = True
    """LTD3: where an epoch's updates are a multiple of lcm(policy_delay, info_every) (and the actor's place is
    fixed: branchless_delay), the information step takes its fixed place too, with no branch: a GPU copies every
    buffer a branch passes through (44 kernels of a fused LTD3 update's 116, docs/benchmarks.md) and reads its
    predicate back to the host. The same updates (tests/test_td3.py). Other update counts keep the branch; False:
    the branch always (to time against)."""
    update_unroll: int = 1
    """Steps of the update scan unrolled into one loop iteration (lax.scan's unroll). On a GPU each iteration
    waits for the host to read the loop's predicate back and launch the next (docs/benchmarks.md: about as much
    idle as the updates' kernels take); unrolling (lax.scan's `unroll`) makes fewer, longer iterations of the
    same updates in the same order, equal to float rounding (XLA may fuse across the unrolled steps). 1: none."""
    stacked_critics: bool = False
    """The twin critics' parameters stacked on a leading axis, each layer of both one batched matrix product:
    the same critics and updates (equal to float rounding, tests/test_td3.py), fewer kernels per update, for a GPU
    where the updates wait on kernel launches (docs/benchmarks.md). Their independent initial values are drawn
    differently, so a seed's run is not the unstacked one's. Full checkpoints keep the layout they were saved in."""
    fused_agents: bool = False
    """Both agents' updates as one program, vmapped over an agent axis: each agent's networks padded with zeros
    to the wider observation and action widths (and an LTD3 receiver's latent, embedding and posterior given
    to the caregiver as zeros), which zero inputs and outputs keep at zero (agents/fused.py), so each update
    step runs one set of kernels instead of two, for a GPU where the updates wait on kernel launches
    (docs/benchmarks.md). The same updates to float rounding (tests/test_td3.py)."""
    gemm_bias_grads: bool = False
    """Every layer's bias gradient (a sum over the batch) as a matrix product with ones instead of a reduction:
    on a GPU, XLA's column reductions over a batch of 4 096 were a third of a TD3 update's kernel time
    (docs/benchmarks.md). The same networks and updates to float rounding (tests/test_td3.py). Timed on an H200
    it saved 0.5 % of an epoch (the update waits on its launches, not on the reductions), hence off."""
    matmul_precision: str = ""
    """Precision of the float32 matrix products in the gradient updates (not in acting, not in the env): ""
    keeps JAX's setting (JAX_DEFAULT_MATMUL_PRECISION, else its default); "float32" full float32;
    "tensorfloat32" TF32 operands (GPU); "bf16" bfloat16 operands with float32 accumulation (XLA's dot algorithm
    BF16_BF16_F32). The updates are most of a fast TD3 epoch (docs/benchmarks.md); on a CPU only "bf16" rounds."""


# the run fields that choose a GPU's kernels (float rounding only); a CLI sets them together, since each alone may
# contradict the others
KERNEL_FIELDS = ("deterministic_ops", "autotune", "autotune_cache")


def kernel_args(args) -> dict:
    """The KERNEL_FIELDS that a CLI's parsed flags set (its flags share the fields' names; None: not given)."""
    return {k: getattr(args, k) for k in KERNEL_FIELDS if getattr(args, k) is not None}


@dataclass(frozen=True)
class RunConfig:
    seed: int = 0
    """Base seed. Seed i of a multi-seed run draws its randomness from fold_in(PRNGKey(seed), i), so runs
    with different base seeds share no seed, and seed i is the same whatever num_seeds is."""
    num_seeds: int = 1
    """Independent runs trained together in one process (vmapped)."""
    total_steps: int = 6_000_000
    """Env steps per seed (both agents act in each), rounded up to whole epochs."""
    num_envs: int = 2048
    """Parallel environments per seed."""
    steps_per_env: int = 25
    """Steps each environment takes per epoch; an epoch is num_envs × steps_per_env env steps."""
    stagger_starts: bool = True
    """Spread the first episodes' lengths over [1, 200] (env i of each seed starts at step i mod 200), so that
    episodes end at every step instead of all together every 200 steps; the truncated first episodes are
    left out of the episode metrics. False: every env starts at step 0 (lockstep; the paper preset's
    default, whose epochs hold whole episodes)."""
    log_every: int = 1
    """Epochs per jitted call; metrics and progress are reported after each call."""
    checkpoint_every: int = 10
    """Epochs between checkpoints (a final one is always written); a multiple of log_every. A checkpoint
    holds the policies (what evaluation reads); those that `full_checkpoint_every` picks hold the whole
    training state too."""
    full_checkpoint_every: int | None = None
    """Epochs between full checkpoints, those a run resumes from (the whole training state: parameters,
    optimiser states, envs, keys and the TD3 methods' replay buffers); a multiple of checkpoint_every.
    None: every checkpoint is full. The final checkpoint is always full. The TD3 presets write the policies
    often and the state rarely: their buffers make a full checkpoint about 0.45 GB per Jaco seed."""
    keep_checkpoints: int = 3
    """Newest checkpoints kept (older ones are deleted once a newer one is complete), and beyond them the
    newest full checkpoint, which a resume needs; the final checkpoint is the newest and full, so it is
    always kept."""
    devices: int = 1
    """Devices to shard the environments over (data parallel); 0 = all visible, which in a multi-host run
    (train.py --distributed) means every host's. num_envs must be a multiple of it."""
    run_dir: str = "runs/default"
    """Where checkpoints, config.json, metrics.csv and the learning-curve PNG go."""
    deterministic_ops: bool = True
    """On a GPU, compile the run's programs with XLA's deterministic ops, so that a seed repeats bit for bit in
    another process on the same kind of card; without them the kernels XLA's autotuner keeps can differ
    between processes (mjx_assist/training/compile_options.py). No effect on a CPU. False: the autotuner's
    fastest kernels; two runs of a seed then part at float rounding and drift apart."""
    autotune_cache: str = ""
    """With deterministic_ops false, a directory where XLA keeps its autotuner's choices per fusion on a GPU: the
    first compile of a program writes them, and later compiles on this machine read them, so a seed repeats in
    another process on this machine with the autotuned kernels (next19: TD3-TD3 and PPO-LPPO-adv bit for bit).
    Another machine autotunes anew unless the directory travels. "" keeps none. No effect on a CPU."""
    autotune: bool = True
    """With deterministic_ops false, False compiles the run's programs on a GPU with XLA's autotuner off
    (xla_gpu_autotune_level 0): XLA's default kernels, the same in every process, so a seed repeats on any
    machine with the same card and software without the deterministic ops' cost (next17: TD3-TD3 bit for bit;
    next20 on an H200: PPO-LPPO-adv's epoch 5.6 % longer than autotuned, against 62 % with the ops). No effect
    on a CPU."""


@dataclass(frozen=True)
class TrainConfig:
    method: str = "ppo-lppo-adv"
    """Learner pairing, a key of mjx_assist.agents.methods.METHODS (ppo-ppo, ppo-lppo, ppo-lppo-adv,
    td3-td3, td3-ltd3, td3-ltd3-adv)."""
    env: EnvConfig = field(default_factory=EnvConfig)
    ppo: PPOConfig = field(default_factory=PPOConfig)
    latent: LatentConfig = field(default_factory=LatentConfig)
    td3: TD3Config = field(default_factory=TD3Config)
    run: RunConfig = field(default_factory=RunConfig)

    def __post_init__(self):
        from mjx_assist.agents.methods import METHODS

        _choice("method", self.method, METHODS)
        _choice("env.robot", self.env.robot, ROBOTS)
        _choice("env.human", self.env.human, HUMAN_MODES)
        _choice("env.robot_angles", self.env.robot_angles, ROBOT_ANGLES)
        _choice("env.impl", self.env.impl, IMPLS)
        _check(self.env.warp_graph in ("", *WARP_GRAPHS), f"env.warp_graph must be '' (MJX's choice) or one of "
               f"{', '.join(WARP_GRAPHS)}, got {self.env.warp_graph!r}")
        _check(self.env.matmul_precision in PHYSICS_PRECISIONS,
               f"env.matmul_precision must be '' or 'float32', got {self.env.matmul_precision!r}")
        _choice("ppo.init", self.ppo.init, INITS)
        p, z, r = self.ppo, self.latent, self.run
        for name, value in [("ppo.pi_lr", p.pi_lr), ("ppo.vf_lr", p.vf_lr), ("ppo.target_kl", p.target_kl),
                            ("ppo.clip_ratio", p.clip_ratio), ("latent.posterior_lr", z.posterior_lr),
                            ("ppo.pi_out_scale", p.pi_out_scale)]:
            _check(value > 0, f"{name} must be positive, got {value}")
        for name, value in [("ppo.gamma", p.gamma), ("ppo.lam", p.lam), ("latent.epsilon", z.epsilon)]:
            _check(0 <= value <= 1, f"{name} must be in [0, 1], got {value}")
        _check(z.alpha >= 0, f"latent.alpha must be non-negative, got {z.alpha}")
        for name, value in [("ppo.train_pi_iters", p.train_pi_iters), ("ppo.train_v_iters", p.train_v_iters),
                            ("latent.train_q_iters", z.train_q_iters), ("latent.latent_dim", z.latent_dim),
                            ("latent.candidates", z.candidates), ("latent.value_states", z.value_states),
                            ("run.num_seeds", r.num_seeds), ("run.total_steps", r.total_steps),
                            ("run.num_envs", r.num_envs), ("run.steps_per_env", r.steps_per_env),
                            ("run.log_every", r.log_every), ("run.checkpoint_every", r.checkpoint_every),
                            ("run.keep_checkpoints", r.keep_checkpoints)]:
            _check(isinstance(value, int) and value >= 1, f"{name} must be an integer of at least 1, got {value!r}")
        for name, hidden in [("ppo.hidden", p.hidden), ("latent.hidden", z.hidden),
                             ("latent.posterior_hidden", z.posterior_hidden)]:
            _check(len(hidden) > 0 and all(isinstance(h, int) and h > 0 for h in hidden),
                   f"{name} must be positive integers, got {hidden!r}")
        t = self.td3
        for name, value in [("td3.pi_lr", t.pi_lr), ("td3.q_lr", t.q_lr), ("td3.info_lr", t.info_lr),
                            ("td3.update_ratio", t.update_ratio)]:
            _check(value > 0, f"{name} must be positive, got {value}")
        for name, value in [("td3.gamma", t.gamma), ("td3.polyak", t.polyak), ("td3.info_b1", t.info_b1),
                            ("td3.info_weight_clip", t.info_weight_clip)]:
            _check(0 <= value <= 1, f"{name} must be in [0, 1], got {value}")
        _check(0 <= t.average_polyak < 1, f"td3.average_polyak must be in [0, 1), got {t.average_polyak}")
        for name, value in [("td3.act_noise", t.act_noise), ("td3.target_noise", t.target_noise),
                            ("td3.noise_clip", t.noise_clip), ("td3.start_steps", t.start_steps),
                            ("td3.update_after", t.update_after)]:
            _check(value >= 0, f"{name} must be non-negative, got {value}")
        for name, value in [("td3.batch_size", t.batch_size), ("td3.replay_size", t.replay_size),
                            ("td3.policy_delay", t.policy_delay), ("td3.embed_max", t.embed_max),
                            ("td3.info_every", t.info_every), ("td3.update_unroll", t.update_unroll)]:
            _check(isinstance(value, int) and value >= 1, f"{name} must be an integer of at least 1, got {value!r}")
        _check(t.compute_dtype in ("float32", "bfloat16"),
               f"td3.compute_dtype must be 'float32' or 'bfloat16', got {t.compute_dtype!r}")
        _check(t.matmul_precision in MATMUL_PRECISIONS, f"td3.matmul_precision must be one of "
               f"{', '.join(repr(k) for k in MATMUL_PRECISIONS)}, got {t.matmul_precision!r}")
        for name, hidden in [("td3.hidden", t.hidden), ("td3.posterior_hidden", t.posterior_hidden)]:
            _check(len(hidden) > 0 and all(isinstance(h, int) and h > 0 for h in hidden),
                   f"{name} must be positive integers, got {hidden!r}")
        _check(not t.fused_agents or METHODS[self.method].off_policy,
               f"td3.fused_agents fuses the TD3 methods' updates; {self.method} has none")
        if METHODS[self.method].off_policy:
            _check(self.steps_per_epoch <= t.replay_size,
                   f"an epoch's {self.steps_per_epoch} transitions exceed td3.replay_size ({t.replay_size})")
        _check(isinstance(r.devices, int) and r.devices >= 0,
               f"run.devices must be a non-negative integer, got {r.devices!r}")
        _check(self.env.impl == "jax" or r.devices == 1,
               f"env.impl {self.env.impl!r} runs on one device (its contact buffer is shared by all envs, not split "
               f"along them): run.devices must be 1, got {r.devices}")
        _check(r.devices == 0 or r.num_envs % r.devices == 0,
               f"run.num_envs ({r.num_envs}) must be a multiple of run.devices ({r.devices})")
        _check(isinstance(r.autotune_cache, str),
               f"run.autotune_cache must be a directory path, got {r.autotune_cache!r}")
        _check(not (r.autotune_cache and r.deterministic_ops),
               "run.autotune_cache keeps the autotuner's choices, which the deterministic ops do without: set "
               "run.deterministic_ops false with it (train.py --no-deterministic-ops)")
        _check(isinstance(r.autotune, bool), f"run.autotune must be true or false, got {r.autotune!r}")
        _check(r.autotune or not r.deterministic_ops,
               "run.autotune false is a route to a repeatable seed without the deterministic ops: set "
               "run.deterministic_ops false with it (train.py --no-deterministic-ops --no-autotune)")
        _check(r.autotune or not r.autotune_cache,
               "run.autotune_cache keeps the autotuner's choices, and run.autotune false turns the autotuner off: "
               "set one of them")
        _check(r.checkpoint_every % r.log_every == 0,
               f"run.checkpoint_every ({r.checkpoint_every}) must be a multiple of run.log_every ({r.log_every})")
        full = r.full_checkpoint_every
        _check(full is None or (isinstance(full, int) and full >= 1 and full % r.checkpoint_every == 0),
               f"run.full_checkpoint_every must be None or a positive multiple of run.checkpoint_every "
               f"({r.checkpoint_every}), got {full!r}")

    # ------------------------------------------------------------------------------------- derived sizes
    @property
    def env_worlds(self) -> int | None:
        """make_env's `worlds` for this run: MuJoCo Warp's contact buffer serves every env of every seed
        stepped together; None for the JAX backend."""
        return self.run.num_envs * self.run.num_seeds if self.env.impl == "warp" else None

    @property
    def steps_per_epoch(self) -> int:
        return self.run.num_envs * self.run.steps_per_env

    @property
    def num_epochs(self) -> int:
        return -(-self.run.total_steps // self.steps_per_epoch)

    @property
    def full_checkpoint_every(self) -> int:
        """Epochs between full checkpoints (run.full_checkpoint_every, None resolved)."""
        return self.run.full_checkpoint_every or self.run.checkpoint_every

    def is_full_checkpoint(self, epoch: int) -> bool:
        """Whether the checkpoint written after `epoch` epochs holds the whole training state."""
        return epoch % self.full_checkpoint_every == 0 or epoch >= self.num_epochs

    @property
    def updates_per_epoch(self) -> int:
        """Gradient updates per agent after each epoch of the off-policy loop."""
        return max(1, round(self.td3.update_ratio * self.steps_per_epoch))

    # -------------------------------------------------------------------------------------- constructors
    @classmethod
    def preset(cls, name: str = "fast", **overrides) -> TrainConfig:
        """`fast`: thousands of envs, short per-env segments (GPU), staggered starts. `paper`: 4000 steps per
        epoch as in the paper (20 envs × one whole 200-step episode each, in lockstep: the batch Spinning Up
        collects with one env).
        `overrides` are top-level fields (method=..., env=EnvConfig(...)) or run fields (num_envs=...).
        `td3` is merged into the preset's TD3 settings: a dict sets exactly its keys; a TD3Config sets the
        fields that differ from TD3Config's defaults (so TD3Config(act_noise=0.2) keeps the fast preset's
        batch and update ratio; to set a field back to its default over a preset, name it in a dict)."""
        from mjx_assist.agents.methods import METHODS

        _choice("preset", name, PRESETS)
        run_fields = {f.name for f in dataclasses.fields(RunConfig)}
        run_kw = {k: overrides.pop(k) for k in list(overrides) if k in run_fields}
        method = METHODS.get(overrides.get("method", cls.method))
        td3 = TD3Config()
        if method is not None and method.off_policy:
            # the evaluation point of the paper's TD3 rows (TD3-TD3 and TD3-LTD3 degrade later)
            run_kw.setdefault("total_steps", method.paper_steps)
            if name == "paper":  # Spinning Up: one env, 50 updates of batch 100 after every 50 steps
                run_kw = {"num_envs": 1, "steps_per_env": 50, "log_every": 100, "checkpoint_every": 1000,
                          "stagger_starts": False, **run_kw}
            else:  # thousands of envs: batches of 1024, one update per 8 transitions (each sampled ~128 times,
                # Spinning Up's ~100); 1/128 did not learn Jaco in 2 M steps (docs/results.md, A/B of 2026-12-21).
                # 4 096 envs x 2 steps with 128 fused updates of batch 4 096 (~64 draws) takes 2.2x less wall
                # time, but 13 TD3-TD3 runs of it averaged 53 against this preset's 100+, and its partners
                # lowered every test column of the protocol's table (docs/results.md, 2026-12-25)
                run_kw = {"num_envs": 1024, "steps_per_env": 8, **run_kw}
                td3 = TD3Config(batch_size=1024, update_ratio=1 / 8)
            # the policies at every checkpoint, the replay buffers (GBs at 5 seeds) at every tenth
            run_kw.setdefault("full_checkpoint_every", 10 * run_kw.get("checkpoint_every", RunConfig.checkpoint_every))
        if "td3" in overrides:
            overrides["td3"] = _merge_td3(td3, overrides["td3"])
        elif td3 != TD3Config():
            overrides["td3"] = td3
        if name == "paper" and not (method is not None and method.off_policy):
            # one episode per env and epoch, as Spinning Up's single env collects 20 whole episodes
            run_kw = {"num_envs": 20, "steps_per_env": EPISODE_STEPS, "checkpoint_every": 50,
                      "log_every": 10, "stagger_starts": False, **run_kw}
        unknown = set(overrides) - {f.name for f in dataclasses.fields(cls)}
        _check(not unknown, f"unknown config fields: {', '.join(sorted(unknown))}")
        return cls(run=RunConfig(**run_kw), **overrides)

    def with_run(self, **kw) -> TrainConfig:
        return dataclasses.replace(self, run=dataclasses.replace(self.run, **kw))

    def to_json(self) -> str:
        return json.dumps(dataclasses.asdict(self), indent=1)

    @classmethod
    def from_json(cls, text: str) -> TrainConfig:
        d = json.loads(text)
        parts = {"env": EnvConfig, "ppo": PPOConfig, "latent": LatentConfig, "td3": TD3Config, "run": RunConfig}
        kw = {}
        for name, part in parts.items():
            values = {**_BEFORE_FIELD.get(name, {}), **d.get(name, {})}
            for field, kept in _REMOVED.get(name, {}).items():
                _check(values.pop(field, kept) == kept, f"{name}.{field} is no longer built (its runs cannot resume)")
            kw[name] = part(**{k: tuple(v) if isinstance(v, list) else v for k, v in values.items()})
        return cls(method=d["method"], **kw)


# What a config written before a field existed meant (the defaults have changed since): such a run was
# initialised, and started its envs, the old way.
_BEFORE_FIELD = {"ppo": {"init": "flax", "pi_out_scale": 1.0},
                 "run": {"stagger_starts": False, "deterministic_ops": False}}
# Fields since removed, and the value at which a config that has one means what it means now (docs/benchmarks.md):
# td3.concurrent_updates ran an epoch's updates on a second GPU stream, which XLA did not overlap with the rollout
# (next19); td3.packed_info carried LTD3's information-step branch as one vector, no faster (next16); td3.predraw
# drew an epoch's update batches before the update loop, 0.1-0.4 % off an epoch (next15)
_REMOVED = {"td3": {"concurrent_updates": False, "packed_info": False, "predraw": False}}


def _merge_td3(base: TD3Config, override) -> TD3Config:
    """A preset's TD3 settings with a user's: a dict's keys, or a TD3Config's fields that differ from the
    defaults (a field left at its default cannot be told from one set to it)."""
    if isinstance(override, TD3Config):
        default = TD3Config()
        override = {f.name: getattr(override, f.name) for f in dataclasses.fields(TD3Config)
                    if getattr(override, f.name) != getattr(default, f.name)}
    _check(isinstance(override, dict),
           f"td3 must be a TD3Config or a dict of its fields, got {type(override).__name__}")
    unknown = set(override) - {f.name for f in dataclasses.fields(TD3Config)}
    _check(not unknown, f"unknown td3 fields: {', '.join(sorted(unknown))}")
    return dataclasses.replace(base, **override)


def _choice(name, value, valid):
    _check(value in valid, f"unknown {name} {value!r}; valid: {', '.join(valid)}")


def _check(ok, message):
    if not ok:
        raise ValueError(message)

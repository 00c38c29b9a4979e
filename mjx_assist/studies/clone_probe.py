"""How well a policy-sized network imitates the scripted feeder, given the arm angles wrapped or as sin/cos.

The caregiver observes its arm angles wrapped to [-pi, pi) (spec 6). Jaco's continuous joints start within
0.5 rad of the wrap in most initial states, so a learner sees its inputs jump by 2 pi during a feed while the
right action does not change. This probe measures what the input form costs a (64, 64) tanh MLP, the
caregiver policy's own architecture, with the learning problem taken out: it records the feeder's actions
on `demos` episodes (acting with Gaussian noise so that the states also cover off-path ones, labelled with
the noise-free action), fits one MLP per form by least squares on three quarters of the episodes, reports the
error on the rest, and runs each clone deterministically on `envs` fresh episodes with a still person.

    python -m mjx_assist.studies.clone_probe --robot jaco --seed 0 --json docs/bench/clone/jaco_s0.json

About six minutes on a 2-core CPU. Fewer demonstrations than the default 128 do not cover the initial
states: with 16 the clones' held-out error exceeds the labels' variance.

The sin/cos clone reads the wrapped env's observation converted by `to_sincos`, the layout of
`make_env(robot, robot_angles="sincos")` (tests/test_env.py checks that they agree).
"""

from __future__ import annotations

import argparse
import json

import jax
import jax.numpy as jnp
import optax

from mjx_assist.agents.networks import MLP
from mjx_assist.envs import EPISODE_STEPS, ROBOTS, make_env
from mjx_assist.studies.feeder import make_feeder
from mjx_assist.studies.rollout import make_episodes, summarise

FORMS = ("wrapped", "sincos")
HIDDEN = (64, 64)


def to_sincos(robot_obs, angles: slice):
    """A wrapped robot observation with its angles replaced by their sines, then their cosines."""
    q = robot_obs[..., angles]
    return jnp.concatenate([robot_obs[..., :angles.start], jnp.sin(q), jnp.cos(q), robot_obs[..., angles.stop:]], -1)


def collect(env, num_envs: int, key, noise: float):
    """Robot observations [T, N, 25] of feeder episodes acted with N(0, noise^2) on the actions, and the
    feeder's noise-free action [T, N, 7] at each."""
    feeder = make_feeder(env)

    @jax.jit
    def run(key):
        key_reset, key_act = jax.random.split(key)
        state = jax.vmap(env.reset)(jax.random.split(key_reset, num_envs))

        def body(state, key):
            clean = feeder(state.obs, None)
            acted = dict(clean, robot=clean["robot"] + noise * jax.random.normal(key, clean["robot"].shape))
            return jax.vmap(env.step)(state, acted), (state.obs["robot"], clean["robot"])

        _, (obs, actions) = jax.lax.scan(body, state, jax.random.split(key_act, EPISODE_STEPS))
        return obs, actions

    return run(key)


def fit(x, y, key, steps: int = 4000, lr: float = 1e-3):
    """Full-batch Adam on the mean squared error of MLP(HIDDEN) from x [n, d] to y [n, k]; returns
    (x -> prediction, the fitted parameters)."""
    net = MLP(HIDDEN, y.shape[-1])
    params = net.init(key, x[:1])
    opt = optax.adam(lr)

    def loss(p):
        return jnp.mean((net.apply(p, x) - y) ** 2)

    @jax.jit
    def train(params):
        def step(carry, _):
            p, s = carry
            g = jax.grad(loss)(p)
            u, s = opt.update(g, s, p)
            return (optax.apply_updates(p, u), s), None

        (params, _), _ = jax.lax.scan(step, (params, opt.init(params)), None, length=steps)
        return params

    params = train(params)
    return (lambda inputs: net.apply(params, inputs)), params


def _flat(a):
    return a.reshape(-1, a.shape[-1])


def probe(robot: str, demos: int, envs: int, noise: float, seed: int, steps: int) -> dict:
    env = make_env(robot)
    angles = env.robot_obs_slices["angles"]
    key_demo, key_fit, key_eval = jax.random.split(jax.random.PRNGKey(seed), 3)
    obs, actions = collect(env, demos, key_demo, noise)
    split = max(1, demos * 3 // 4)  # whole episodes held out
    inputs = {"wrapped": obs, "sincos": to_sincos(obs, angles)}
    # how often a demonstration's wrapped input jumps (a joint crossing +-pi), and the labels' spread (the
    # error of predicting their mean), to read the fits' errors against
    jumps = (jnp.abs(jnp.diff(obs[..., angles], axis=0)) > jnp.pi).any(-1)  # [T-1, N]
    out = {"robot": robot, "demos": demos, "held_out": demos - split, "envs": envs, "noise": noise, "seed": seed,
           "fit_steps": steps, "hidden": list(HIDDEN),
           "demo_episodes_with_a_wrap": float(jumps.any(0).mean()),
           "demo_wrap_steps_per_episode": float(jumps.sum(0).mean()),
           "label_variance": float(jnp.mean(jnp.var(_flat(actions[:, split:]), axis=0))), "forms": {}}
    for form in FORMS:
        x = inputs[form]
        predict, _ = fit(_flat(x[:, :split]), _flat(actions[:, :split]), key_fit, steps=steps)
        err = {name: float(jnp.mean((predict(_flat(x[:, sl])) - _flat(actions[:, sl])) ** 2))
               for name, sl in (("train_mse", slice(None, split)), ("held_out_mse", slice(split, None)))}

        def policy(o, key, form=form, predict=predict):
            r = o["robot"] if form == "wrapped" else to_sincos(o["robot"], angles)
            return {"robot": predict(r), "human": jnp.zeros((r.shape[0], env.action_size["human"]))}

        sums = jax.device_get(make_episodes(env, envs, policy)(key_eval))
        out["forms"][form] = {**err, "episodes": summarise(sums)}
    return out


def add_clone_args(p: argparse.ArgumentParser, demos_help: str):
    """The flags of the clone's data and fit, shared with warm_start_probe."""
    p.add_argument("--robot", default="jaco", help=f"one of: {', '.join(ROBOTS)}")
    p.add_argument("--demos", type=int, default=128, help=demos_help)
    p.add_argument("--noise", type=float, default=0.3, help="std of the noise on the feeder's acted actions")
    p.add_argument("--fit-steps", type=int, default=4000)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--json", help="write the result here")


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_clone_args(p, "feeder episodes recorded (a quarter held out)")
    p.add_argument("--envs", type=int, default=16, help="episodes each clone is run for")
    args = p.parse_args(argv)
    if args.robot not in ROBOTS:
        p.error(f"unknown robot {args.robot!r}; valid: {', '.join(ROBOTS)}")
    if args.demos < 2 or args.envs < 1 or args.fit_steps < 1 or args.noise < 0:
        p.error("--demos must be at least 2, --envs and --fit-steps at least 1, --noise at least 0")
    out = probe(args.robot, args.demos, args.envs, args.noise, args.seed, args.fit_steps)
    print(f"{args.robot}: {out['demo_episodes_with_a_wrap']:.0%} of the demonstrations cross the wrap "
          f"({out['demo_wrap_steps_per_episode']:.1f} steps each); held-out label variance {out['label_variance']:.4f}")
    for form, r in out["forms"].items():
        ret, eaten, spilled = (r["episodes"][k] for k in ("return", "eaten", "spilled"))
        print(f"{args.robot} {form:8s} mse train {r['train_mse']:.4f} held-out {r['held_out_mse']:.4f}  "
              f"return {ret[0]:7.1f} ± {ret[1]:.1f}  eaten {eaten[0]:.2f}  spilled {spilled[0]:.2f}")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(out, f, indent=1)


if __name__ == "__main__":
    main()

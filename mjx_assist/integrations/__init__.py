"""Adapters that let outside training code use the feeding envs without reading our internals.

- `gym_env`: Gymnasium single and vector envs (ids `mjx_assist/FeedingJaco-v1`, `mjx_assist/FeedingJacoHuman-v1`,
  ...), registered by `import mjx_assist` when gymnasium is installed (`gym_registration`).
- `jaxmarl_env`: JaxMARL's MultiAgentEnv interface, pure and jit/vmap-able.

Assistive Gym's names themselves (`make_env("FeedingJacoHuman-v1")`) live with the envs: `mjx_assist.envs.ENV_IDS`.
"""

"""Learners for the two agents: shared rollout pieces, PPO, LPPO and adversarial style sampling."""

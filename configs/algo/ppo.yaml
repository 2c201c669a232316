defaults:
  - actor_critic_schema
name: ppo

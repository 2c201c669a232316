defaults:
  - actor_critic_schema
name: a2c
